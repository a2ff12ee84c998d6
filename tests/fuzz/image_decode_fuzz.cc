// The image decoders of metrics/base/image_decode.h on the bytes themselves: the PNG layout,
// one-channel samples, colour as cv::imdecode gave it and the texture read.
#include <cstddef>
#include <cstdint>

#include "metrics/base/image_decode.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = rio10::fuzz::AsText(data, size);
  const auto layout = rio10::ReadPngLayout(bytes, "fuzz.png");
  const auto grey = rio10::DecodeGreyPng(bytes, "fuzz.png");
  const auto color = rio10::DecodeColorImage(bytes, "fuzz.jpg");
  const auto texture = rio10::DecodeTextureImage(bytes, "mesh.refined_0.png");
  (void)layout;
  (void)grey;
  (void)color;
  (void)texture;
  return 0;
}
