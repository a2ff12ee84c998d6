# Embree ray casting, mesh loading and image writers (PNG through libpng, JPEG through
# TurboJPEG; textures are decoded by metrics/base/image_decode.h). No OpenCV, no OpenImageIO.
rio10_library(render DEPS rio10_metrics embree TBB::tbb PNG::PNG PkgConfig::TURBOJPEG
              tinyobjloader::tinyobjloader)
# The SIMD lanes must round as the scalar shading: no contraction into fused multiply-adds.
set_source_files_properties(lane_shading.cc lane_shading_avx512.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
