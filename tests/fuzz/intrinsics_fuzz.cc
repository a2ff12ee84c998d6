// intrinsics.txt: ParseIntrinsicsTable.
#include <cstddef>
#include <cstdint>

#include "eval/dataset/benchmark.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto table = rio10::ParseIntrinsicsTable(rio10::fuzz::AsText(data, size), "intrinsics.txt");
  (void)table;
  return 0;
}
