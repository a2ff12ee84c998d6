// errors.txt: ParseErrorsFile; a parsed file is written back and read again.
#include <cstddef>
#include <cstdint>

#include "eval/formats/errors_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parsed = rio10::ParseErrorsFile(rio10::fuzz::AsText(data, size), "errors.txt");
  if (parsed.ok()) {
    const auto again = rio10::ParseErrorsFile(rio10::FormatErrorsFile(*parsed), "errors.txt");
    if (!again.ok()) __builtin_trap();  // our own output must read back
  }
  return 0;
}
