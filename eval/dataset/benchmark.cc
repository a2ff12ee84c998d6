#include "eval/dataset/benchmark.h"

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "metrics/base/file_io.h"

namespace rio10 {
namespace internal {
extern const std::string_view kOfficialMetadataJson;
extern const std::string_view kOfficialIntrinsicsTxt;
}  // namespace internal

namespace {

Expected<SequenceId> SequenceField(const nlohmann::json& value, std::string_view name,
                                   std::size_t entry) {
  const std::string where = std::string(name) + ": entry " + std::to_string(entry) + ": ";
  if (!value.is_string()) return Error{where + "sequence ids must be strings"};
  std::string why;
  const auto id = ParseSequenceId(value.get<std::string>(), &why);
  if (!id) return Error{where + "'" + value.get<std::string>() + "': " + why};
  return *id;
}

}  // namespace

std::string_view SplitName(Split split) {
  switch (split) {
    case Split::kTrain:
      return "train";
    case Split::kVal:
      return "val";
    case Split::kTest:
      return "test";
  }
  return "?";
}

std::optional<Split> ParseSplit(std::string_view name) {
  if (name == "train") return Split::kTrain;
  if (name == "val") return Split::kVal;
  if (name == "test") return Split::kTest;
  return std::nullopt;
}

Expected<std::map<SequenceId, Intrinsics>> ParseIntrinsicsTable(std::string_view text,
                                                                std::string_view name) {
  std::map<SequenceId, Intrinsics> table;
  std::istringstream lines{std::string(text)};
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string sequence_text;
    Intrinsics k;
    std::string extra;
    const std::string where = std::string(name) + ":" + std::to_string(line_number) + ": ";
    if (!(fields >> sequence_text >> k.fx >> k.fy >> k.cx >> k.cy) || (fields >> extra)) {
      return Error{where + "expected `seqXX_YY fx fy cx cy`, got '" + line + "'"};
    }
    std::string why;
    const auto sequence = ParseSequenceId(sequence_text, &why);
    if (!sequence) return Error{where + "'" + sequence_text + "': " + why};
    if (!(k.fx > 0 && k.fy > 0)) return Error{where + "focal lengths must be positive"};
    if (!table.emplace(*sequence, k).second) {
      return Error{where + sequence_text + " is listed twice"};
    }
  }
  if (table.empty()) return Error{std::string(name) + ": no intrinsics found"};
  return table;
}

Expected<Benchmark> Benchmark::Parse(std::string_view metadata_json, std::string_view metadata_name,
                                     std::string_view intrinsics_txt,
                                     std::string_view intrinsics_name) {
  Benchmark benchmark;
  const nlohmann::json root = nlohmann::json::parse(metadata_json, nullptr, false);
  if (root.is_discarded()) return Error{std::string(metadata_name) + ": not valid JSON"};
  if (!root.is_array()) return Error{std::string(metadata_name) + ": expected a JSON array"};
  for (std::size_t i = 0; i < root.size(); ++i) {
    const nlohmann::json& entry = root[i];
    if (!entry.is_object() || !entry.contains("train") || !entry.contains("val") ||
        !entry.contains("test") || !entry["test"].is_array()) {
      return Error{std::string(metadata_name) + ": entry " + std::to_string(i) +
                   ": expected {\"train\": ..., \"val\": ..., \"test\": [...]}"};
    }
    SceneSplit scene;
    auto train = SequenceField(entry["train"], metadata_name, i);
    if (!train) return train.error();
    auto val = SequenceField(entry["val"], metadata_name, i);
    if (!val) return val.error();
    scene.train = *train;
    scene.val = *val;
    scene.scene = scene.train.scene;
    for (const auto& test_value : entry["test"]) {
      auto test = SequenceField(test_value, metadata_name, i);
      if (!test) return test.error();
      scene.test.push_back(*test);
    }
    benchmark.scenes_.push_back(std::move(scene));
  }
  auto intrinsics = ParseIntrinsicsTable(intrinsics_txt, intrinsics_name);
  if (!intrinsics) return intrinsics.error();
  benchmark.intrinsics_ = std::move(*intrinsics);
  return benchmark;
}

const Benchmark& Benchmark::Official() {
  static const Benchmark official =
      Parse(internal::kOfficialMetadataJson, "official metadata.json",
            internal::kOfficialIntrinsicsTxt, "official intrinsics.txt")
          .value();
  return official;
}

Expected<Benchmark> Benchmark::Load(const std::filesystem::path& metadata_json,
                                    const std::filesystem::path& intrinsics_txt) {
  auto metadata = ReadFile(metadata_json);
  if (!metadata) return metadata.error();
  auto intrinsics = ReadFile(intrinsics_txt);
  if (!intrinsics) return intrinsics.error();
  return Parse(*metadata, metadata_json.string(), *intrinsics, intrinsics_txt.string());
}

Expected<Benchmark> Benchmark::ForDataset(const std::filesystem::path& root) {
  // Each file on its own: a dataset may bring only its intrinsics.txt (or only its split).
  const auto metadata = root / "metadata.json";
  const auto intrinsics = root / "intrinsics.txt";
  const bool own_metadata = std::filesystem::exists(metadata);
  const bool own_intrinsics = std::filesystem::exists(intrinsics);
  if (!own_metadata && !own_intrinsics) return Official();
  std::string metadata_text(internal::kOfficialMetadataJson);
  std::string intrinsics_text(internal::kOfficialIntrinsicsTxt);
  if (own_metadata) {
    auto text = ReadFile(metadata);
    if (!text) return text.error();
    metadata_text = std::move(*text);
  }
  if (own_intrinsics) {
    auto text = ReadFile(intrinsics);
    if (!text) return text.error();
    intrinsics_text = std::move(*text);
  }
  return Parse(metadata_text, own_metadata ? metadata.string() : "official metadata.json",
               intrinsics_text, own_intrinsics ? intrinsics.string() : "official intrinsics.txt");
}

std::vector<SequenceId> Benchmark::Sequences(Split split) const {
  std::vector<SequenceId> sequences;
  for (const SceneSplit& scene : scenes_) {
    switch (split) {
      case Split::kTrain:
        sequences.push_back(scene.train);
        break;
      case Split::kVal:
        sequences.push_back(scene.val);
        break;
      case Split::kTest:
        sequences.insert(sequences.end(), scene.test.begin(), scene.test.end());
        break;
    }
  }
  std::sort(sequences.begin(), sequences.end());
  return sequences;
}

std::optional<Split> Benchmark::SplitOf(SequenceId sequence) const {
  for (const SceneSplit& scene : scenes_) {
    if (scene.train == sequence) return Split::kTrain;
    if (scene.val == sequence) return Split::kVal;
    for (const SequenceId& test : scene.test) {
      if (test == sequence) return Split::kTest;
    }
  }
  return std::nullopt;
}

std::optional<SequenceId> Benchmark::TrainOf(SequenceId sequence) const {
  for (const SceneSplit& scene : scenes_) {
    if (scene.scene == sequence.scene) return scene.train;
  }
  return std::nullopt;
}

Expected<Intrinsics> Benchmark::IntrinsicsOf(SequenceId sequence) const {
  const auto it = intrinsics_.find(sequence);
  if (it == intrinsics_.end()) {
    return Error{"no intrinsics for " + sequence.ToString() + " in the benchmark definition"};
  }
  return it->second;
}

}  // namespace rio10
