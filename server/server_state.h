// What the routes of one LeaderboardServer share: its options, the database pool, the store,
// the split frames, the caches, the login limiter, the counters and the upload slots. Filled by
// Start (leaderboard_server.cc) and read-only afterwards except the thread-safe members.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "eval/dataset/dataset.h"
#include "server/board_cache.h"
#include "server/bundle_cache.h"
#include "server/db_pool.h"
#include "server/leaderboard_server.h"
#include "server/login_limiter.h"
#include "server/server_metrics.h"
#include "server/upload_slots.h"
#include "submissions/upload_intake.h"
#include "submissions/upload_store.h"

namespace httplib {
struct Response;
}

namespace rio10 {

struct ServerState {
  ServerOptions options;
  std::unique_ptr<DbPool> db_pool;
  std::optional<UploadStore> store;
  std::optional<Dataset> dataset;
  std::vector<FrameId> val_frames;
  std::vector<FrameId> test_frames;
  // For the convention hints of uploads (inverted poses, quaternion order); the test ones
  // are hidden: their hints carry no number.
  std::vector<PoseRecord> val_ground_truth;
  std::vector<PoseRecord> test_ground_truth;
  std::unique_ptr<WorkerPool> workers;
  std::unique_ptr<LoginLimiter> login_limiter;
  BoardCache board_cache;
  BundleCache bundle_cache;
  ServerCounters counters;
  UploadSlots upload_slots;  // one upload per user at a time

  // A database connection, or nullopt with the 503 answer set.
  std::optional<DbPool::Lease> Db(httplib::Response& res);
  IntakeContext Intake() const;
};

}  // namespace rio10
