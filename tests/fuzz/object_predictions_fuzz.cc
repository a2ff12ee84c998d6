// Object predictions (text and JSON form): ReadObjectPredictions (the bytes go to a scratch
// file), then the problem descriptions.
#include <cstddef>
#include <cstdint>

#include "eval/formats/object_predictions_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path =
      rio10::fuzz::WriteScratchFile("predictions.txt", rio10::fuzz::AsText(data, size));
  const auto file = rio10::ReadObjectPredictions(path);
  if (file.ok()) {
    for (const auto& problem : file->problems) (void)rio10::DescribeProblem(problem);
  }
  return 0;
}
