// The steps of `rio10 demo`, one function each: the synthetic world, the baselines, stats.txt,
// the offline scores, retrieval and objects, the local leaderboard. Each step runs the verbs a
// user would run (printing their command lines) and reuses what an earlier run wrote.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "metrics/base/expected.h"

namespace rio10 {

struct DemoOptions {
  std::string dir = "demo";  // working folder
  int scenes = 2;            // synthetic rooms
  int frames = 100;          // per sequence
  std::string host = "127.0.0.1";
  int port = 8010;
  // The leaderboard database: "" is DIR/leaderboard.sqlite; another SQLite file or a
  // postgresql:// URI (uploads then live in the database, no DIR/uploads).
  std::string db;
  bool no_serve = false;           // stop after the offline reports
  bool exit_after_submit = false;  // stop the leaderboard once the baselines are scored
  bool quiet = false;              // no progress lines in the steps
};

// The folders and files of one demo run, all under `work`.
struct DemoPaths {
  explicit DemoPaths(const std::filesystem::path& work_dir);
  std::filesystem::path work, world, hidden, predictions, stats;
  std::filesystem::path Predictions(const std::string& method, const std::string& split) const;
};

// 1. The world and its hidden test ground truth (skipped when it exists).
Status MakeDemoWorld(const DemoPaths& paths, const DemoOptions& options);
// 2. The retrieval and pnp baselines on val and test.
Status RunDemoBaselines(const DemoPaths& paths, const DemoOptions& options);
// 3. stats.txt of both splits, copied beside the hidden ground truth for the scorer.
Status MakeDemoStats(const DemoPaths& paths, const DemoOptions& options);
// 4. `rio10 eval` of the val baselines with the challenge breakdown, `rio10 compare` of them;
// their report pages.
Expected<std::vector<std::filesystem::path>> ScoreDemoBaselines(const DemoPaths& paths);
// 5. Scene retrieval (3D-3D, 2D-3D) and the "nothing moved" object baseline; their pages.
Expected<std::vector<std::filesystem::path>> ScoreDemoRetrievalAndObjects(const DemoPaths& paths);
// 6. `rio10 serve` as a child process, the baselines submitted; waits for it unless
// exit_after_submit. Prints the val and test boards, the address and `reports` (once).
Status ServeDemoLeaderboard(const DemoPaths& paths, const DemoOptions& options,
                            const std::vector<std::filesystem::path>& reports);

// All the steps in order; prints the report pages (and the leaderboard address).
Status RunDemoPipeline(const DemoOptions& options);

}  // namespace rio10
