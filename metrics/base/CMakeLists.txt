# The base layer below metrics/: error values, images, file reading and atomic writing,
# progress lines. std and the C library only (plus zlib for gzip).
rio10_library(base DEPS Threads::Threads ZLIB::ZLIB)
