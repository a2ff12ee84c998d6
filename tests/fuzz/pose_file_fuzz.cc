// Pose files: ParsePoseFile in every convention, then ValidatePoseFile against a small frame
// list (with and without ground truth) and both forms of the report. Dumping the JSON report
// must not throw (it is the body of the server's answer).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "eval/dataset/benchmark.h"
#include "eval/formats/pose_file.h"
#include "submissions/validation.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

struct SplitFixture {
  std::vector<rio10::FrameId> frames;
  std::vector<rio10::PoseRecord> ground_truth;
};

// Ten frames of each of the first two val sequences; ground truth for the first sequence.
const SplitFixture& Fixture() {
  static const SplitFixture fixture = [] {
    SplitFixture made;
    const auto sequences = rio10::Benchmark::Official().Sequences(rio10::Split::kVal);
    for (std::size_t s = 0; s < sequences.size() && s < 2; ++s) {
      for (int index = 0; index < 10; ++index) {
        const rio10::FrameId frame{sequences[s], index};
        made.frames.push_back(frame);
        if (s != 0) continue;
        rio10::PoseRecord record;
        record.frame = frame;
        record.world_from_cam.translation = Eigen::Vector3d(0.5 * index, 1.0, 2.0);
        made.ground_truth.push_back(record);
      }
    }
    return made;
  }();
  return fixture;
}

void Check(const rio10::PoseFile& file) {
  const SplitFixture& fixture = Fixture();
  rio10::ValidationOptions options;
  options.benchmark = &rio10::Benchmark::Official();
  for (const auto* ground_truth :
       {static_cast<const std::vector<rio10::PoseRecord>*>(nullptr), &fixture.ground_truth}) {
    const rio10::ValidationReport report =
        rio10::ValidatePoseFile(file, rio10::Split::kVal, fixture.frames, ground_truth, options);
    const std::string json = rio10::ValidationReportToJson(report).dump();
    const std::string text = rio10::FormatValidationText(report);
    if (json.empty() || text.empty()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto contents = rio10::fuzz::AsText(data, size);
  for (const auto convention :
       {rio10::PoseConvention::kCameraToWorld, rio10::PoseConvention::kWorldToCamera,
        rio10::PoseConvention::kKapture}) {
    rio10::PoseFileOptions options;
    options.convention = convention;
    options.max_decompressed_bytes = std::size_t{16} << 20;  // keep a gzip bomb fast
    Check(rio10::ParsePoseFile(contents, "PRED.txt", options));
  }
  return 0;
}
