// `rio10 retrieval`: scene retrieval top-k accuracy (SPEC section 7) of scene graphs:
// DIR/summary.json, summary.txt, ranks.txt, report.html.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "metrics/base/file_io.h"
#include "eval/scoring/report_html.h"
#include "eval/scoring/retrieval_report.h"
#include "eval/cli/verbs.h"

namespace rio10 {

int RunRetrieval(int argc, char** argv) {
  namespace fs = std::filesystem;
  CLI::App app{
      "Score scene retrieval (SPEC section 7, thesis Ch. 7): each query graph ranks the pool of "
      "reference-scan graphs by the Jaccard or Szymkiewicz-Simpson similarity of their "
      "multisets (objects as (label, count) pairs; optionally also (subject, object) label "
      "edges and (subject, predicate, object) triples). 3D-3D queries are re-scan graphs; "
      "2D-3D queries are the graphs of single frames (instances visible in "
      "ROOT/semantics/<rescan>/frame-*.instances.png, the relationships among them, "
      "left/right/front/behind dropped). Top-1/3/5 with ties counted pessimistically. Writes "
      "DIR/summary.json, summary.txt, ranks.txt, report.html.",
      "rio10 retrieval"};
  fs::path objects_path, relationships_path, frames_root, annotations_path, out_dir;
  std::string queries = "rescans", similarity = "jaccard", parts = "graph";
  RetrievalOptions options;
  app.add_option("--objects", objects_path, "3DSSG objects.json (every scan's nodes)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--relationships", relationships_path, "3DSSG relationships.json")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--annotations", annotations_path,
                 "3RScan.json: each scene's \"reference\" is the true reference of its \"scans\" "
                 "(default: RIO10 ids, seqXX_01 is the reference of seqXX_YY)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", frames_root,
                 "dataset ROOT holding semantics/<rescan>/frame-NNNNNN.instances.png (needed for "
                 "--queries frames)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--queries", queries, "rescans (3D-3D) or frames (2D-3D)")
      ->check(CLI::IsMember({"rescans", "frames"}))
      ->capture_default_str();
  app.add_option("--similarity", similarity, "jaccard or simpson (Szymkiewicz-Simpson)")
      ->check(CLI::IsMember({"jaccard", "simpson"}))
      ->capture_default_str();
  app.add_option("--parts", parts, "nodes (objects only) or graph (objects, edges, relationships)")
      ->check(CLI::IsMember({"nodes", "graph"}))
      ->capture_default_str();
  app.add_option("--min-pixels", options.min_visible_px,
                 "2D-3D: pixels an instance needs in a frame to count as visible")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--out", out_dir, "output folder DIR (created)")->required();
  app.add_flag("--quiet", options.quiet, "no progress line, print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.queries = queries == "frames" ? RetrievalQueries::kFrames : RetrievalQueries::kRescans;
  options.similarity =
      similarity == "simpson" ? SetSimilarity::kSzymkiewiczSimpson : SetSimilarity::kJaccard;
  options.parts = parts == "nodes" ? GraphParts::kNodes : GraphParts::kGraph;
  if (options.queries == RetrievalQueries::kFrames && frames_root.empty()) {
    std::fprintf(stderr, "rio10 retrieval: --queries frames needs --frames ROOT\n");
    return 2;
  }
  auto fail = [](const std::string& message) {
    std::fprintf(stderr, "rio10 retrieval: %s\n", message.c_str());
    return 1;
  };
  const auto graphs = ReadSceneGraphs(objects_path, relationships_path);
  if (!graphs) return fail(graphs.message());
  ScanRoles roles;
  if (!annotations_path.empty()) {
    const auto annotations = ReadObjectAnnotations(annotations_path);
    if (!annotations) return fail(annotations.message());
    roles = ScanRolesFromAnnotations(*annotations);
  } else {
    auto from_ids = ScanRolesFromRio10Ids(*graphs);
    if (!from_ids) return fail(from_ids.message());
    roles = std::move(*from_ids);
  }
  const auto evaluation = EvaluateRetrieval(*graphs, roles, frames_root, options);
  if (!evaluation) return fail(evaluation.message());

  auto path_or_null = [](const fs::path& p) {
    return p.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.string());
  };
  const nlohmann::json option_json = {{"objects", objects_path.string()},
                                      {"relationships", relationships_path.string()},
                                      {"annotations", path_or_null(annotations_path)},
                                      {"frames", path_or_null(frames_root)},
                                      {"queries", queries},
                                      {"similarity", similarity},
                                      {"parts", parts},
                                      {"min_pixels", options.min_visible_px}};
  const std::string text = FormatRetrievalSummaryText(*evaluation, options);
  if (Status s = WriteFileAtomically(out_dir / "summary.json",
                                     RetrievalSummaryJson(*evaluation, option_json).dump(2) + "\n");
      !s) {
    return fail(s.message());
  }
  if (Status s = WriteFileAtomically(out_dir / "summary.txt", text); !s) return fail(s.message());
  if (Status s = WriteFileAtomically(out_dir / "ranks.txt", FormatRetrievalRanks(*evaluation));
      !s) {
    return fail(s.message());
  }
  if (Status s =
          WriteReportHtml(out_dir / "report.html", RetrievalReportDocument(*evaluation, options));
      !s) {
    return fail(s.message());
  }
  if (!options.quiet) std::printf("%swrote %s\n", text.c_str(), out_dir.string().c_str());
  return 0;
}

}  // namespace rio10
