#include "eval/scoring/retrieval_outputs.h"

#include <utility>

#include "eval/scoring/report_html.h"
#include "eval/scoring/retrieval_report.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

nlohmann::json PathOrNull(const std::filesystem::path& path) {
  return path.empty() ? nlohmann::json(nullptr) : nlohmann::json(path.string());
}

}  // namespace

Expected<ScanRoles> ReadScanRoles(const std::filesystem::path& annotations,
                                  const SceneGraphs& graphs) {
  if (annotations.empty()) return ScanRolesFromRio10Ids(graphs);
  const auto read = ReadObjectAnnotations(annotations);
  if (!read) return read.error();
  return ScanRolesFromAnnotations(*read);
}

nlohmann::json RetrievalOptionsJson(const RetrievalScoringRequest& request) {
  const RetrievalOptions& options = request.options;
  return {{"objects", request.objects.string()},
          {"relationships", request.relationships.string()},
          {"annotations", PathOrNull(request.annotations)},
          {"frames", PathOrNull(request.frames_root)},
          {"queries", std::string(RetrievalQueriesName(options.queries))},
          {"similarity", std::string(SetSimilarityName(options.similarity))},
          {"parts", std::string(GraphPartsName(options.parts))},
          {"min_pixels", options.min_visible_px}};
}

Status WriteRetrievalOutputs(const RetrievalScoringRequest& request,
                             const RetrievalEvaluation& evaluation) {
  const std::filesystem::path& out = request.out_dir;
  const nlohmann::json summary = RetrievalSummaryJson(evaluation, RetrievalOptionsJson(request));
  if (Status s = WriteFileAtomically(out / "summary.json", summary.dump(2) + "\n"); !s) return s;
  if (Status s = WriteFileAtomically(out / "summary.txt",
                                     FormatRetrievalSummaryText(evaluation, request.options));
      !s) {
    return s;
  }
  if (Status s = WriteFileAtomically(out / "ranks.txt", FormatRetrievalRanks(evaluation)); !s) {
    return s;
  }
  return WriteReportHtml(out / "report.html", RetrievalReportDocument(evaluation, request.options));
}

Expected<std::string> ScoreRetrievalToFolder(const RetrievalScoringRequest& request) {
  const auto graphs = ReadSceneGraphs(request.objects, request.relationships);
  if (!graphs) return graphs.error();
  const Expected<ScanRoles> roles = ReadScanRoles(request.annotations, *graphs);
  if (!roles) return roles.error();
  const auto evaluation = EvaluateRetrieval(*graphs, *roles, request.frames_root, request.options);
  if (!evaluation) return evaluation.error();
  if (Status s = WriteRetrievalOutputs(request, *evaluation); !s) return s.error();
  return FormatRetrievalSummaryText(*evaluation, request.options);
}

}  // namespace rio10
