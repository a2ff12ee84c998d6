# The base layer below metrics/: error values, images, whole-file reading and atomic writing,
# gzip, line/token/number parsing, capped problem lists, SIMD dispatch, progress lines.
# std and the C library only (plus zlib for gzip).
rio10_library(base DEPS Threads::Threads ZLIB::ZLIB)
