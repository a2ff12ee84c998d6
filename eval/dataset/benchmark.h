// The benchmark definition: which sequences train, validate and test per scene, and the
// intrinsics of every sequence. The official RIO10 files (docs/FORMATS.md#dataset-layout, shipped
// in eval/dataset/benchmark_data/ and compiled into the binary) or a dataset's own metadata.json
// and intrinsics.txt (the synthetic world writes both).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "eval/formats/frame_id.h"
#include "metrics/base/expected.h"
#include "metrics/camera.h"

namespace rio10 {

enum class Split { kTrain, kVal, kTest };

std::string_view SplitName(Split split);                 // "train", "val", "test"
std::optional<Split> ParseSplit(std::string_view name);  // accepts those three

struct SceneSplit {
  int scene = 0;
  SequenceId train;
  SequenceId val;
  std::vector<SequenceId> test;
};

class Benchmark {
 public:
  // The official RIO10 split and intrinsics, as shipped.
  static const Benchmark& Official();
  // Files in the official formats: metadata.json (array of {"train","val","test":[...]})
  // and intrinsics.txt (lines `seqXX_YY fx fy cx cy`, for 540 x 960 images).
  static Expected<Benchmark> Load(const std::filesystem::path& metadata_json,
                                  const std::filesystem::path& intrinsics_txt);
  static Expected<Benchmark> Parse(std::string_view metadata_json, std::string_view metadata_name,
                                   std::string_view intrinsics_txt,
                                   std::string_view intrinsics_name);
  // ROOT/metadata.json and ROOT/intrinsics.txt, each where it exists, the official file
  // where it does not (a dataset may bring only its own intrinsics or only its own split).
  static Expected<Benchmark> ForDataset(const std::filesystem::path& root);

  const std::vector<SceneSplit>& scenes() const { return scenes_; }
  // Sequences of a split, ordered by scene then scan.
  std::vector<SequenceId> Sequences(Split split) const;
  // The split a sequence belongs to, or nullopt if the benchmark does not list it.
  std::optional<Split> SplitOf(SequenceId sequence) const;
  // The training (reference) sequence of a sequence's scene.
  std::optional<SequenceId> TrainOf(SequenceId sequence) const;
  // Intrinsics for the full-size 540 x 960 colour image, or an error naming the sequence.
  Expected<Intrinsics> IntrinsicsOf(SequenceId sequence) const;
  const std::map<SequenceId, Intrinsics>& intrinsics() const { return intrinsics_; }

 private:
  std::vector<SceneSplit> scenes_;
  std::map<SequenceId, Intrinsics> intrinsics_;
};

// Reads a `seqXX_YY fx fy cx cy` file (the official intrinsics.txt format); `name` labels
// error messages. Exposed for `--intrinsics FILE` options.
Expected<std::map<SequenceId, Intrinsics>> ParseIntrinsicsTable(std::string_view text,
                                                                std::string_view name);

}  // namespace rio10
