#include "server/scoring.h"

#include <cstdio>
#include <memory>

#include "eval/dataset/dataset.h"
#include "eval/dataset/depth_store.h"
#include "eval/formats/json_file.h"
#include "eval/formats/pose_file.h"
#include "eval/scoring/object_aligned_labels_render.h"
#include "eval/scoring/sequence_scores.h"

namespace rio10 {

Status SortDepthStoresBySplit(const std::vector<std::filesystem::path>& files,
                              std::optional<std::filesystem::path>& val,
                              std::optional<std::filesystem::path>& test) {
  for (const std::filesystem::path& file : files) {
    Expected<DepthStore> store = DepthStore::Open(file);
    if (!store.ok()) return Error{"--depth-store: " + store.message()};
    if (store->split() == Split::kTrain) {
      return Error{"--depth-store " + file.string() +
                   ": a store of the train split (pack val or "
                   "test with `rio10 pack-depth --split`)"};
    }
    std::optional<std::filesystem::path>& slot = store->split() == Split::kVal ? val : test;
    if (slot) {
      return Error{"--depth-store: " + slot->string() + " and " + file.string() +
                   " both hold the " + std::string(SplitName(store->split())) + " split"};
    }
    slot = file;
  }
  return OkStatus();
}

Expected<Scorer> MakeEvaluationScorer(const ScoringConfig& config) {
  Expected<Dataset> dataset = Dataset::Open(config.data_root);
  if (!dataset.ok()) return dataset.error();
  if (!std::filesystem::is_regular_file(config.hidden_gt_dir / "test_gt.txt")) {
    return Error{"--hidden-gt " + config.hidden_gt_dir.string() + ": no test_gt.txt"};
  }
  auto shared = std::make_shared<const Dataset>(std::move(*dataset));
  return Scorer(
      [shared, config](const ClaimedJob& job, const std::string& contents) -> Expected<JobResult> {
        const bool test = job.split == "test";
        PoseFileOptions parse_options;
        parse_options.convention = job.convention;  // as chosen at upload
        const PoseFile predictions = ParsePoseFile(contents, job.file_name, parse_options);
        if (!predictions.usable()) {
          // Validated at upload; only a parser change between upload and scoring gets here.
          return Error{job.file_name + " no longer passes validation (" +
                       std::to_string(predictions.error_count()) +
                       " errors); run `rio10 validate` on it and upload it again"};
        }
        EvaluateOptions options;
        options.split = test ? Split::kTest : Split::kVal;
        if (test) {
          options.ground_truth_file = config.hidden_gt_dir / "test_gt.txt";
          options.release = config.test_release;
        } else if (std::filesystem::is_regular_file(config.hidden_gt_dir / "val_gt.txt")) {
          options.ground_truth_file = config.hidden_gt_dir / "val_gt.txt";
        }
        if (std::filesystem::is_regular_file(config.hidden_gt_dir / "stats.txt")) {
          options.stats_file = config.hidden_gt_dir / "stats.txt";
        }
        options.in_callers_arena = true;  // the worker pool's arena of --score-threads
        options.depth_store = test ? config.test_depth_store : config.val_depth_store;
        options.quiet = true;
        options.sequence_lengths = DefaultSequenceLengths();       // the method page's Fig. 8.7
        options.instance_renderer = RenderInstancesFromLabelsPly;  // test: no semantics/
        Expected<EvaluationResult> result = Evaluate(*shared, predictions, options);
        if (!result.ok()) {
          if (!config.quiet) {
            std::fprintf(stderr, "submission %lld: scoring failed: %s\n",
                         static_cast<long long>(job.submission_id), result.message().c_str());
          }
          if (test) {
            // The message may quote the hidden ground truth: the user gets a generic reason.
            return Error{
                "scoring failed on the server's side (reference data problem); the "
                "administrators can see the details in the server log. This did not "
                "use your quota: failed jobs do not count"};
          }
          return Error{"scoring failed: " + result.message()};
        }
        // Public answers name no path of the server's (the hidden folder holds stats.txt).
        if (result->summary.contains("stats") && result->summary["stats"].is_object()) {
          result->summary["stats"]["file"] = "stats.txt";
        }
        JobResult out;
        out.summary_json = DumpJson(result->summary);
        out.summary_text = result->summary_text;
        if (!test) out.errors_text = FormatErrorsFile(result->errors);
        return out;
      });
}

}  // namespace rio10
