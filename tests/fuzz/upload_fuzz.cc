// Upload decoding: DecodeUpload (plain text or gzip, with a decompression limit); a decoded
// upload is then parsed as a pose file, as the server does.
#include <cstddef>
#include <cstdint>

#include "eval/formats/pose_file.h"
#include "submissions/upload_store.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kLimit = std::size_t{16} << 20;
  const auto decoded = rio10::DecodeUpload(rio10::fuzz::AsText(data, size), kLimit);
  if (decoded.failure == rio10::DecodeFailure::kNone) {
    if (decoded.text.size() > kLimit) __builtin_trap();  // the limit must hold
    (void)rio10::ParsePoseFile(decoded.text, "upload.txt");
  }
  return 0;
}
