#include "eval/scoring/retrieval_queries.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>

#include "eval/dataset/dataset.h"
#include "eval/formats/frame_id.h"
#include "metrics/base/progress.h"
#include "metrics/retrieval_ranking.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

struct Pool {
  std::vector<std::string> ids;
  std::vector<SceneGraphMultisets> sets;
  std::map<std::string, std::size_t> index;
};

RetrievalQueryResult Rank(const Pool& pool, const SceneGraphMultisets& query,
                          const std::string& query_name, const std::string& truth,
                          const RetrievalOptions& options) {
  std::vector<double> scores(pool.ids.size());
  for (std::size_t i = 0; i < pool.ids.size(); ++i) {
    scores[i] = GraphSimilarity(query, pool.sets[i], options.similarity, options.parts);
  }
  const std::size_t truth_index = pool.index.at(truth);
  const QueryRank rank = RankQuery(scores, truth_index);
  return {query_name,         truth, rank.rank, pool.ids[rank.best_index], rank.best_score,
          scores[truth_index]};
}

std::string FrameStem(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "frame-%06d", index);
  return buffer;
}

// frame-NNNNNN.instances.png files of one folder, sorted by index.
std::vector<std::pair<int, fs::path>> InstanceImages(const fs::path& dir) {
  std::vector<std::pair<int, fs::path>> images;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto index = FrameIndexOfFileName(name);
    if (index && name == FrameStem(*index) + ".instances.png") {
      images.emplace_back(*index, entry.path());
    }
  }
  std::sort(images.begin(), images.end());
  return images;
}

// The references with a graph, each once, in the roles' order.
Expected<Pool> BuildPool(const SceneGraphs& graphs, const ScanRoles& roles) {
  Pool pool;
  for (const std::string& reference : roles.references) {
    const SceneGraph* graph = graphs.Find(reference);
    if (graph == nullptr || pool.index.contains(reference)) continue;
    pool.index[reference] = pool.ids.size();
    pool.ids.push_back(reference);
    pool.sets.push_back(BuildMultisets(*graph));
  }
  if (pool.ids.empty()) {
    return Error{"no reference scan (" + std::to_string(roles.references.size()) + " known from " +
                 roles.source + ") has a graph in objects.json"};
  }
  return pool;
}

// Scans with a graph that the roles name neither a reference nor a re-scan.
std::size_t CountUnassignedScans(const SceneGraphs& graphs, const ScanRoles& roles) {
  std::set<std::string> known(roles.references.begin(), roles.references.end());
  for (const auto& [rescan, reference] : roles.reference_of_rescan) known.insert(rescan);
  std::size_t unassigned = 0;
  for (const ScanGraph& scan : graphs.scans) unassigned += known.contains(scan.scan) ? 0 : 1;
  return unassigned;
}

using RescanAndReference = std::pair<std::string, std::string>;

// The re-scans that can be queried, in id order; counts the others in `evaluation`.
std::vector<RescanAndReference> QueryableRescans(const SceneGraphs& graphs, const ScanRoles& roles,
                                                 const Pool& pool,
                                                 RetrievalEvaluation& evaluation) {
  std::vector<RescanAndReference> rescans;
  for (const auto& [rescan, reference] : roles.reference_of_rescan) {
    ++evaluation.rescans;
    if (graphs.Find(rescan) == nullptr) {
      ++evaluation.rescans_without_graph;
    } else if (!pool.index.contains(reference)) {
      ++evaluation.rescans_without_reference_graph;
    } else {
      rescans.emplace_back(rescan, reference);
    }
  }
  return rescans;
}

// The instance ids (as graph node ids) with at least min_px pixels in an instance image.
std::set<std::string> VisibleInstances(const InstanceImage& image, int min_px) {
  std::map<std::uint16_t, int> pixels;
  for (const std::uint16_t id : image.pixels) {
    if (id != 0) ++pixels[id];
  }
  std::set<std::string> visible;
  for (const auto& [id, count] : pixels) {
    if (count >= min_px) visible.insert(std::to_string(id));
  }
  return visible;
}

// One query per instance image of each re-scan: the subgraph of the instances it shows.
Status RankFrameQueries(const SceneGraphs& graphs, const Pool& pool,
                        const std::vector<RescanAndReference>& rescans, const fs::path& frames_root,
                        const RetrievalOptions& options, RetrievalEvaluation& evaluation) {
  struct FrameQuery {
    const std::string* rescan;
    const std::string* reference;
    int index;
    fs::path image;
  };
  std::vector<FrameQuery> frames;
  for (const auto& [rescan, reference] : rescans) {
    const auto images = InstanceImages(frames_root / "semantics" / rescan);
    if (images.empty()) ++evaluation.rescans_without_frames;
    for (const auto& [index, path] : images) frames.push_back({&rescan, &reference, index, path});
  }
  std::vector<RetrievalQueryResult> results(frames.size());
  std::vector<char> empty(frames.size(), 0);
  std::mutex error_mutex;
  std::optional<Error> first_error;
  Progress progress("frames", frames.size(), options.quiet);
  tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t i) {
    const FrameQuery& frame = frames[i];
    const auto image = ReadInstancePng(frame.image);
    if (!image) {
      const std::lock_guard lock(error_mutex);
      if (!first_error) first_error = image.error();
      return;
    }
    const SceneGraph sub = FrameSubgraph(*graphs.Find(*frame.rescan),
                                         VisibleInstances(*image, options.min_visible_px));
    empty[i] = sub.nodes.empty() ? 1 : 0;
    results[i] = Rank(pool, BuildMultisets(sub), *frame.rescan + "/" + FrameStem(frame.index),
                      *frame.reference, options);
    progress.Advance();
  });
  progress.Finish();
  if (first_error) return *first_error;
  for (const char e : empty) evaluation.frames_without_instances += e;
  evaluation.queries = std::move(results);
  return OkStatus();
}

Error NoQueryError(const RetrievalEvaluation& evaluation, const fs::path& frames_root,
                   const RetrievalOptions& options) {
  return Error{"no query to evaluate: " + std::to_string(evaluation.rescans) + " re-scans known, " +
               std::to_string(evaluation.rescans_without_graph) + " without a graph, " +
               std::to_string(evaluation.rescans_without_reference_graph) +
               " whose reference has no graph" +
               (options.queries == RetrievalQueries::kFrames
                    ? ", " + std::to_string(evaluation.rescans_without_frames) +
                          " without instance images under " + (frames_root / "semantics").string()
                    : std::string())};
}

}  // namespace

ScanRoles ScanRolesFromAnnotations(const ObjectAnnotations& annotations) {
  ScanRoles roles;
  roles.source = "annotations";
  for (const SceneAnnotation& scene : annotations.scenes) {
    roles.references.push_back(scene.reference);
    for (const RescanAnnotation& rescan : scene.rescans) {
      roles.reference_of_rescan[rescan.id] = scene.reference;
    }
  }
  return roles;
}

Expected<ScanRoles> ScanRolesFromRio10Ids(const SceneGraphs& graphs) {
  ScanRoles roles;
  roles.source = "rio10-ids";
  std::set<std::string> references;
  for (const ScanGraph& scan : graphs.scans) {
    std::string why;
    const auto id = ParseSequenceId(scan.scan, &why);
    if (!id) {
      return Error{"scan \"" + scan.scan +
                   "\" is not a RIO10 id (seqXX_YY), so its reference is unknown: pass "
                   "--annotations 3RScan.json (" +
                   why + ")"};
    }
    const std::string reference = SequenceId{id->scene, 1}.ToString();
    references.insert(reference);
    if (id->scan != 1) roles.reference_of_rescan[scan.scan] = reference;
  }
  roles.references.assign(references.begin(), references.end());
  return roles;
}

Expected<RetrievalEvaluation> EvaluateRetrieval(const SceneGraphs& graphs, const ScanRoles& roles,
                                                const fs::path& frames_root,
                                                const RetrievalOptions& options) {
  RetrievalEvaluation evaluation;
  evaluation.reference_source = roles.source;
  auto pool = BuildPool(graphs, roles);
  if (!pool) return pool.error();
  evaluation.pool = pool->ids;
  evaluation.unassigned_scans += CountUnassignedScans(graphs, roles);
  const std::vector<RescanAndReference> rescans =
      QueryableRescans(graphs, roles, *pool, evaluation);
  if (options.queries == RetrievalQueries::kRescans) {
    for (const auto& [rescan, reference] : rescans) {
      evaluation.queries.push_back(
          Rank(*pool, BuildMultisets(*graphs.Find(rescan)), rescan, reference, options));
    }
  } else if (auto s = RankFrameQueries(graphs, *pool, rescans, frames_root, options, evaluation);
             !s) {
    return s.error();
  }
  if (evaluation.queries.empty()) return NoQueryError(evaluation, frames_root, options);
  std::vector<int> ranks;
  for (const RetrievalQueryResult& q : evaluation.queries) ranks.push_back(q.rank);
  for (const int k : {1, 3, 5}) evaluation.top_k[k] = TopKAccuracy(ranks, k);
  return evaluation;
}

}  // namespace rio10
