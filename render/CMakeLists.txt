# Embree ray casting, mesh loading and image writers (PNG through libpng, JPEG through
# TurboJPEG; textures are decoded by metrics/base/image_decode.h). No OpenCV, no OpenImageIO.
rio10_library(render DEPS rio10_metrics embree TBB::tbb PNG::PNG PkgConfig::TURBOJPEG
              tinyobjloader::tinyobjloader)
