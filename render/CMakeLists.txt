# Embree ray casting, mesh loading and image writers.
rio10_folder(render DEPS rio10_metrics embree TBB::tbb PkgConfig::OIIO ${OpenCV_LIBS}
             tinyobjloader::tinyobjloader PkgConfig::SPNG ZLIB::ZLIB)
