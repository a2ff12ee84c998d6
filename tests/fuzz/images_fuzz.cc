// Depth, colour and instance images: ReadDepthPng, ReadColorImage and ReadInstancePng on the
// same bytes (written to a scratch file named like the dataset's files).
#include <cstddef>
#include <cstdint>

#include "eval/dataset/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = rio10::fuzz::AsText(data, size);
  const auto depth =
      rio10::ReadDepthPng(rio10::fuzz::WriteScratchFile("frame-000000.rendered.depth.png", bytes));
  const auto color =
      rio10::ReadColorImage(rio10::fuzz::WriteScratchFile("frame-000000.color.jpg", bytes));
  const auto instances =
      rio10::ReadInstancePng(rio10::fuzz::WriteScratchFile("frame-000000.instances.png", bytes));
  (void)depth;
  (void)color;
  (void)instances;
  return 0;
}
