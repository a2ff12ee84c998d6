# Every dependency comes from a Debian package (see scripts/setup.sh for the list).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# imgcodecs only for tests (the reference the image decoders and writers are compared with).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Qhull REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)  # the PostgreSQL backend
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)  # depth store codec
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # depth store checksums
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)  # PNG decoding (metrics/base/image_decode.h)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)  # JPEG decoding (same), writing
find_package(PNG REQUIRED)  # PNG writing (render/image_writers.cc: the bytes OpenCV wrote)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
if(RIO10_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # OpenImageIO only for the test that compares the texture decoder with it (image_decode_test).
  # Debian's OpenImageIO CMake config references tools it does not install: use pkg-config.
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
  include(GoogleTest)
endif()
if(RIO10_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(RIO10_BUILD_PYTHON)
  # Debian's interpreter first (python3-numpy, -matplotlib, -pytest install there), not one
  # found earlier on PATH (pyenv, conda) that lacks them; -DPython_EXECUTABLE=... overrides.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()
