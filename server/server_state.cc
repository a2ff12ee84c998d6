#include "server/server_state.h"

#include "server/http_answers.h"

namespace rio10 {

std::optional<DbPool::Lease> ServerState::Db(httplib::Response& res) {
  Expected<DbPool::Lease> lease = db_pool->Acquire();
  if (DatabaseFailed(res, lease)) return std::nullopt;
  return std::move(*lease);
}

IntakeContext ServerState::Intake() const {
  IntakeContext context;
  context.benchmark = &dataset->benchmark();
  context.val_frames = &val_frames;
  context.test_frames = &test_frames;
  context.val_ground_truth = &val_ground_truth;
  context.test_ground_truth = &test_ground_truth;
  context.store = &*store;
  context.limits = options.limits;
  context.max_decompressed_bytes = options.max_decompressed_bytes;
  return context;
}

}  // namespace rio10
