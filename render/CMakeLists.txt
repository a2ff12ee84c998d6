# Embree ray casting, mesh loading and image writers.
rio10_library(render DEPS rio10_metrics embree TBB::tbb PkgConfig::OIIO opencv_core opencv_imgcodecs
              tinyobjloader::tinyobjloader)
