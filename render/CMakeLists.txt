# Embree ray casting, mesh loading and image writers (OpenCV imgcodecs only to encode PNG and
# JPEG; textures are decoded by metrics/base/image_decode.h, no longer by OpenImageIO).
rio10_library(render DEPS rio10_metrics embree TBB::tbb opencv_core opencv_imgcodecs
              tinyobjloader::tinyobjloader)
