#include "server/dataset_fingerprint.h"

#include <system_error>

#include "metrics/base/file_io.h"
#include "submissions/crypto.h"

namespace rio10 {

Expected<std::string> DatasetFingerprint(const Dataset& dataset,
                                         const std::filesystem::path& hidden_gt_dir) {
  std::string digest_input;
  for (const Split split : {Split::kVal, Split::kTest}) {
    Expected<std::vector<FrameId>> frames = dataset.ListFrames(split);
    if (!frames.ok()) return frames.error();
    digest_input.append(split == Split::kVal ? "val\n" : "test\n");
    for (const FrameId& frame : *frames) {
      std::error_code ec;
      const std::uintmax_t depth_bytes = std::filesystem::file_size(dataset.DepthPath(frame), ec);
      digest_input.append(std::to_string(frame.Key())).append(" ");
      digest_input.append(ec ? std::string("-") : std::to_string(depth_bytes)).append("\n");
    }
  }
  for (const char* name : {"test_gt.txt", "val_gt.txt"}) {
    const std::filesystem::path path = hidden_gt_dir / name;
    Expected<std::string> text = ReadFile(path);
    digest_input.append(name).append("\n");
    if (text) digest_input.append(Sha256Hex(*text)).append("\n");
  }
  return Sha256Hex(digest_input);
}

}  // namespace rio10
