// stats.txt: ParseStatsTable, then a lookup of every row.
#include <cstddef>
#include <cstdint>

#include "eval/formats/stats_table.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto table = rio10::ParseStatsTable(rio10::fuzz::AsText(data, size), "stats.txt");
  if (table.ok()) {
    for (const auto& row : table->rows) {
      if (table->Find(row.frame) == nullptr) __builtin_trap();
    }
  }
  return 0;
}
