#include "eval/scoring/sequence_scores.h"

#include <algorithm>
#include <set>

#include "eval/scoring/sequence_predictions.h"

namespace rio10 {
namespace {
using nlohmann::json;

json Get(const json& object, const char* key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

// The `all` row of summary.txt's table, relabelled (the text starts with the header line).
std::string OverallRow(const std::string& summary_text, const std::string& label) {
  std::size_t start = 0;
  while (start < summary_text.size()) {
    const std::size_t end = summary_text.find('\n', start);
    const std::string line = summary_text.substr(start, end - start);
    if (line.rfind("all ", 0) == 0) {
      std::string row = label;
      row.append(label.size() < 14 ? 14 - label.size() : 1, ' ');
      return row + line.substr(std::min<std::size_t>(14, line.size())) + "\n";
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return label + " -\n";
}

std::string HeaderRow(const std::string& summary_text) {
  const std::size_t all = summary_text.find("\nall ");
  if (all == std::string::npos) return "";
  const std::size_t header = summary_text.rfind('\n', all - 1);
  return summary_text.substr(header + 1, all - header);
}

// The metrics of the summary table; the object-aligned failures are the plain predictions' only.
json Entry(int length, const std::string& source, const json& summary) {
  json metrics = Get(summary, "metrics");
  if (metrics.is_object()) metrics.erase("object_aligned_failures");
  return {{"length", length},
          {"source", source},
          {"frames", Get(Get(summary, "frames"), "predicted")},
          {"metrics", std::move(metrics)},
          {"dcre", Get(Get(summary, "curves"), "dcre")}};
}

}  // namespace

std::vector<int> DefaultSequenceLengths() { return {10, 30, 100}; }

Expected<std::vector<RefinedSequenceFile>> RefineSequenceLengths(
    const PoseFile& predictions, const std::vector<PoseRecord>& truth,
    const std::vector<int>& lengths) {
  const std::set<int> asked(lengths.begin(), lengths.end());
  const PoseClusterOptions cluster;
  std::vector<RefinedSequenceFile> out;
  for (const int length : asked) {
    if (length < 1) return Error{"sequence length " + std::to_string(length) + " is below 1"};
    RefinedPredictions refined =
        RefinePredictions(predictions.records, truth, static_cast<std::size_t>(length), cluster);
    RefinedSequenceFile entry;
    entry.length = length;
    entry.file.name = predictions.name + " (sequences of " + std::to_string(length) + ")";
    entry.file.records = std::move(refined.records);
    entry.blended = refined.blended;
    entry.filled = refined.filled;
    out.push_back(std::move(entry));
  }
  return out;
}

SequenceScores SummarizeSequenceLengths(const EvaluationResult& plain,
                                        const std::vector<RefinedSequenceFile>& refined,
                                        const std::vector<EvaluationResult>& results) {
  const PoseClusterOptions cluster;
  const bool one_asked =
      std::any_of(refined.begin(), refined.end(), [](const auto& r) { return r.length == 1; });
  SequenceScores out;
  json lengths = json::array();
  std::string rows;
  if (!one_asked) {
    lengths.push_back(Entry(1, "predictions", plain.summary));
    out.text = HeaderRow(plain.summary_text);
    rows += OverallRow(plain.summary_text, "length 1");
  }
  for (std::size_t k = 0; k < refined.size(); ++k) {
    const EvaluationResult& result = results[k];
    json entry = Entry(refined[k].length, "refined", result.summary);
    entry["blended"] = refined[k].blended;
    entry["filled"] = refined[k].filled;
    lengths.push_back(std::move(entry));
    if (out.text.empty()) out.text = HeaderRow(result.summary_text);
    rows += OverallRow(result.summary_text, "length " + std::to_string(refined[k].length));
  }
  out.json = {{"tracking", "ground truth"},
              {"max_angle_deg", cluster.max_angle_deg},
              {"max_translation_m", cluster.max_translation_m},
              {"lengths", std::move(lengths)}};
  out.text = "\nSequences (windows of S frames, tracking = ground truth; docs/METRICS.md)\n" +
             out.text + rows;
  return out;
}

}  // namespace rio10
