// `rio10 retrieval`: scene retrieval top-k accuracy (docs/METRICS.md#scene-retrieval) of scene
// graphs: DIR/summary.json, summary.txt, ranks.txt, report.html.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/scoring/retrieval_outputs.h"
#include "eval/scoring/retrieval_report.h"

namespace rio10 {
namespace {

// --queries, --similarity, --parts as typed (checked against the library's names).
struct RetrievalOptionNames {
  std::string queries = "rescans", similarity = "jaccard", parts = "graph";
  bool json = false;
};

void AddRetrievalOptions(CLI::App& app, RetrievalScoringRequest& request,
                         RetrievalOptionNames& names) {
  app.add_option("--objects", request.objects, "3DSSG objects.json (every scan's nodes)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--relationships", request.relationships, "3DSSG relationships.json")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--annotations", request.annotations,
                 "3RScan.json: each scene's \"reference\" is the true reference of its \"scans\" "
                 "(default: RIO10 ids, seqXX_01 is the reference of seqXX_YY)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", request.frames_root,
                 "dataset ROOT holding semantics/<rescan>/frame-NNNNNN.instances.png (needed for "
                 "--queries frames)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--queries", names.queries, "rescans (3D-3D) or frames (2D-3D)")
      ->check(CLI::IsMember({"rescans", "frames"}))
      ->capture_default_str();
  app.add_option("--similarity", names.similarity, "jaccard or simpson (Szymkiewicz-Simpson)")
      ->check(CLI::IsMember({"jaccard", "simpson"}))
      ->capture_default_str();
  app.add_option("--parts", names.parts,
                 "nodes (objects only) or graph (objects, edges, relationships)")
      ->check(CLI::IsMember({"nodes", "graph"}))
      ->capture_default_str();
  app.add_option("--min-pixels", request.options.min_visible_px,
                 "2D-3D: pixels an instance needs in a frame to count as visible")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--out", request.out_dir, "output folder DIR (created)")->required();
  cli::AddQuiet(app, request.options.quiet);
  cli::AddJson(app, names.json, "DIR/summary.json");
}

}  // namespace

int RunRetrieval(int argc, char** argv) {
  CLI::App app{
      "Score scene retrieval (docs/METRICS.md#scene-retrieval, thesis Ch. 7): each query graph "
      "ranks the pool of "
      "reference-scan graphs by the Jaccard or Szymkiewicz-Simpson similarity of their "
      "multisets (objects as (label, count) pairs; optionally also (subject, object) label "
      "edges and (subject, predicate, object) triples). 3D-3D queries are re-scan graphs; "
      "2D-3D queries are the graphs of single frames (instances visible in "
      "ROOT/semantics/<rescan>/frame-*.instances.png, the relationships among them, "
      "left/right/front/behind dropped). Top-1/3/5 with ties counted pessimistically. Writes "
      "DIR/summary.json, summary.txt, ranks.txt, report.html.",
      "rio10 retrieval"};
  RetrievalScoringRequest request;
  RetrievalOptionNames names;
  AddRetrievalOptions(app, request, names);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  request.options.queries = *ParseRetrievalQueries(names.queries);
  request.options.similarity = *ParseSetSimilarity(names.similarity);
  request.options.parts = *ParseGraphParts(names.parts);
  if (request.options.queries == RetrievalQueries::kFrames && request.frames_root.empty()) {
    std::fprintf(stderr, "rio10 retrieval: --queries frames needs --frames ROOT\n");
    return cli::kExitUsage;
  }
  const Expected<std::string> summary = ScoreRetrievalToFolder(request);
  if (!summary) {
    std::fprintf(stderr, "rio10 retrieval: %s\n", summary.message().c_str());
    return cli::kExitFailed;
  }
  if (names.json) return cli::PrintResultFile("retrieval", request.out_dir / "summary.json");
  if (!request.options.quiet) {
    std::printf("%swrote %s\n", summary->c_str(), request.out_dir.c_str());
  }
  return 0;
}

}  // namespace rio10
