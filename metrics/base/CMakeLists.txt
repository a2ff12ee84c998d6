# The base layer below metrics/: error values, images, whole-file reading and atomic writing,
# gzip, line/token/number parsing, capped problem lists, SIMD dispatch, progress lines.
# std and the C library only, plus zlib for gzip and the two image decoders (image_decode.h):
# libspng for PNG (libdeflate for its fast path, png_plain_decode.h), libjpeg-turbo's TurboJPEG
# for JPEG. OpenCV and OpenImageIO only in tests (they are what the decoders are compared
# against).
rio10_library(base DEPS Threads::Threads ZLIB::ZLIB PkgConfig::SPNG PkgConfig::DEFLATE
              PkgConfig::TURBOJPEG
              TEST_DEPS opencv_core opencv_imgcodecs PkgConfig::OIIO)
