// Per-frame frame-NNNNNN.pose.txt: ReadPoseMatrixFile (the bytes go to a scratch file).
#include <cstddef>
#include <cstdint>

#include "eval/dataset/dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path =
      rio10::fuzz::WriteScratchFile("frame-000000.pose.txt", rio10::fuzz::AsText(data, size));
  const auto pose = rio10::ReadPoseMatrixFile(path);
  (void)pose;
  return 0;
}
