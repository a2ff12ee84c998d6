#include "submissions/job_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <thread>

#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_backend_test.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

constexpr std::int64_t kNoon = 1'700'000'000 - 1'700'000'000 % 86400 + 43200;  // 12:00 UTC

class JobQueueTest : public testing::LeaderboardBackendTest {
 protected:
  void SetUp() override {
    LeaderboardBackendTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    ASSERT_TRUE(db_->Exec("INSERT INTO users (id, name, created_at) VALUES (1, 'ann', 0), "
                          "(2, 'ben', 0)")
                    .ok());
  }
  std::int64_t Submit(std::int64_t user, const std::string& split, std::int64_t now,
                      SubmissionLimits limits = {100, 100},
                      PoseConvention convention = PoseConvention::kCameraToWorld) {
    NewSubmission s;
    s.convention = convention;
    s.user_id = user;
    s.split = split;
    s.method = "m";
    s.content_sha256 = std::string(64, 'a');
    s.file_name = "pred.txt";
    s.validation_json = "{}";
    Expected<EnqueueOutcome> outcome = EnqueueSubmission(*db_, s, now, limits);
    EXPECT_TRUE(outcome.ok()) << outcome.message();
    last_ = *outcome;
    return outcome->id.value_or(0);
  }
  std::string Status(std::int64_t id) {
    sql::Query q(
        db_->Prepare("SELECT status || ':' || attempts || ':' || "
                     "COALESCE(reason, '') FROM submissions WHERE id = ?1"));
    q.Bind(1, id);
    EXPECT_TRUE(*q.Step());
    return q.GetString(0);
  }
  EnqueueOutcome last_;
};

// The worker reads each upload with the convention it was uploaded with.
TEST_P(JobQueueTest, AClaimCarriesTheStoredConvention) {
  const std::int64_t a = Submit(1, "val", kNoon, {100, 100}, PoseConvention::kWorldToCamera);
  const std::int64_t b = Submit(1, "val", kNoon);
  Expected<std::optional<ClaimedJob>> first = ClaimNextJob(*db_, "w1", kNoon + 5, {});
  ASSERT_TRUE(first.ok() && first->has_value()) << first.message();
  EXPECT_EQ((*first)->submission_id, a);
  EXPECT_EQ((*first)->convention, PoseConvention::kWorldToCamera);
  Expected<std::optional<ClaimedJob>> second = ClaimNextJob(*db_, "w1", kNoon + 5, {});
  ASSERT_TRUE(second.ok() && second->has_value()) << second.message();
  EXPECT_EQ((*second)->submission_id, b);
  EXPECT_EQ((*second)->convention, PoseConvention::kCameraToWorld);
}

TEST_P(JobQueueTest, ClaimsOldestFirstWithALeaseAndAnAttemptCount) {
  const std::int64_t a = Submit(1, "val", kNoon);
  const std::int64_t b = Submit(2, "test", kNoon + 1);
  Expected<std::optional<ClaimedJob>> job = ClaimNextJob(*db_, "w1", kNoon + 5, {});
  ASSERT_TRUE(job.ok()) << job.message();
  ASSERT_TRUE(job->has_value());
  EXPECT_EQ((*job)->submission_id, a);
  EXPECT_EQ((*job)->split, "val");
  EXPECT_EQ((*job)->attempt, 1);
  EXPECT_EQ(Status(a), "running:1:");
  EXPECT_EQ((*ClaimNextJob(*db_, "w2", kNoon + 5, {}))->submission_id, b);
  EXPECT_FALSE(ClaimNextJob(*db_, "w3", kNoon + 5, {})->has_value());
}

TEST_P(JobQueueTest, ConcurrentClaimersOverSeparateConnectionsNeverShareAJob) {
  constexpr int kJobs = 40;
  for (int i = 0; i < kJobs; ++i) Submit(1, "val", kNoon);
  std::mutex mutex;
  std::multiset<std::int64_t> claimed;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
      ASSERT_TRUE(db.ok());
      while (true) {
        Expected<std::optional<ClaimedJob>> job =
            ClaimNextJob(*db, std::string("w").append(std::to_string(t)), kNoon, {});
        ASSERT_TRUE(job.ok()) << job.message();
        if (!job->has_value()) return;
        std::lock_guard<std::mutex> lock(mutex);
        claimed.insert((*job)->submission_id);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(claimed.size(), static_cast<std::size_t>(kJobs));
  EXPECT_EQ(std::set<std::int64_t>(claimed.begin(), claimed.end()).size(),
            static_cast<std::size_t>(kJobs));
}

TEST_P(JobQueueTest, ExpiredLeaseIsRequeuedAndFailsAfterMaxAttempts) {
  QueueOptions options;
  options.lease_s = 10;
  options.max_attempts = 2;
  const std::int64_t id = Submit(1, "val", kNoon);
  ASSERT_TRUE(ClaimNextJob(*db_, "w1", kNoon, options)->has_value());
  // Still leased at +10: nothing to claim.
  EXPECT_FALSE(ClaimNextJob(*db_, "w2", kNoon + 10, options)->has_value());
  // Renewal by the owner extends; by someone else does nothing.
  EXPECT_TRUE(*RenewLease(*db_, id, "w1", kNoon + 5, options));
  EXPECT_FALSE(*RenewLease(*db_, id, "w2", kNoon + 5, options));
  EXPECT_FALSE(ClaimNextJob(*db_, "w2", kNoon + 12, options)->has_value());
  Expected<std::optional<ClaimedJob>> again = ClaimNextJob(*db_, "w2", kNoon + 16, options);
  ASSERT_TRUE(again->has_value());
  EXPECT_EQ((*again)->attempt, 2);
  EXPECT_FALSE(ClaimNextJob(*db_, "w3", kNoon + 40, options)->has_value());
  const std::string status = Status(id);
  EXPECT_EQ(status.rfind("failed:2:scoring stopped unexpectedly 2 times", 0), 0u) << status;
}

TEST_P(JobQueueTest, RequeueOwnerPutsADeadProcessesJobsBack) {
  const std::int64_t id = Submit(1, "val", kNoon);
  ASSERT_TRUE(ClaimNextJob(*db_, "host:123:abc", kNoon, {})->has_value());
  EXPECT_EQ(*RunningOwners(*db_), std::vector<std::string>{"host:123:abc"});
  EXPECT_EQ(*RequeueOwner(*db_, "host:123:abc", {}), 1);
  EXPECT_EQ(Status(id), "queued:1:");
  EXPECT_EQ((*ClaimNextJob(*db_, "host:456:def", kNoon, {}))->attempt, 2);
}

TEST_P(JobQueueTest, ResultIsWrittenOnceEvenWhenTwoWorkersFinish) {
  const std::int64_t id = Submit(1, "val", kNoon);
  ASSERT_TRUE(ClaimNextJob(*db_, "w1", kNoon, {})->has_value());
  JobResult first{"{\"n\":1}", "table 1", std::string("f 0 0 0\n")};
  JobResult second{"{\"n\":2}", "table 2", std::nullopt};
  EXPECT_EQ(*RecordResult(*db_, id, "w1", first, kNoon + 1), RecordOutcome::kRecorded);
  EXPECT_EQ(*RecordResult(*db_, id, "w2", second, kNoon + 2), RecordOutcome::kAlreadyRecorded);
  sql::Query q(db_->Prepare("SELECT COUNT(*), MAX(summary_json), MAX(worker) FROM results"));
  ASSERT_TRUE(*q.Step());
  EXPECT_EQ(q.GetInt64(0), 1);
  EXPECT_EQ(q.GetString(1), "{\"n\":1}");
  EXPECT_EQ(q.GetString(2), "w1");
  EXPECT_EQ(Status(id), "finished:1:");
  // A late failure report cannot undo a recorded result.
  ASSERT_TRUE(FailJob(*db_, id, "late", kNoon + 3).ok());
  EXPECT_EQ(Status(id), "finished:1:");
}

TEST_P(JobQueueTest, FailJobRecordsTheReason) {
  const std::int64_t id = Submit(1, "val", kNoon);
  ASSERT_TRUE(ClaimNextJob(*db_, "w1", kNoon, {})->has_value());
  ASSERT_TRUE(FailJob(*db_, id, "frame seq01_02/frame-000003 has no valid depth", kNoon).ok());
  EXPECT_EQ(Status(id), "failed:1:frame seq01_02/frame-000003 has no valid depth");
}

TEST_P(JobQueueTest, DailyTestQuotaCountsScoredAndDeletedButNotFailedOrVal) {
  const SubmissionLimits limits{3, 100};
  const std::int64_t a = Submit(1, "test", kNoon, limits);
  Submit(1, "test", kNoon + 1, limits);
  const std::int64_t c = Submit(1, "test", kNoon + 2, limits);
  ASSERT_NE(c, 0);
  Submit(1, "val", kNoon + 3, limits);  // val never counts
  EXPECT_NE(last_.id, std::nullopt);
  EXPECT_EQ(Submit(1, "test", kNoon + 4, limits), 0);
  EXPECT_EQ(last_.refusal, EnqueueOutcome::Refusal::kDailyQuota);
  EXPECT_EQ(last_.retry_after_s, 43200 - 4);
  EXPECT_NE(last_.message.find("3 test submissions"), std::string::npos) << last_.message;
  EXPECT_NE(Submit(2, "test", kNoon + 4, limits), 0);  // per user
  // A deleted submission still counts; a failed one gives its slot back.
  ASSERT_TRUE(db_->Exec(std::string("UPDATE submissions SET deleted_at = 1 WHERE id = ")
                            .append(std::to_string(a)))
                  .ok());
  EXPECT_EQ(Submit(1, "test", kNoon + 5, limits), 0);
  ASSERT_TRUE(FailJob(*db_, c, "bad", kNoon + 6).ok());
  EXPECT_NE(Submit(1, "test", kNoon + 7, limits), 0);
  EXPECT_EQ(Submit(1, "test", kNoon + 8, limits), 0);
  // The next UTC day starts afresh.
  EXPECT_NE(Submit(1, "test", kNoon + 43200, limits), 0);
}

TEST_P(JobQueueTest, ConcurrentJobsPerUserAreCapped) {
  const SubmissionLimits limits{100, 2};
  const std::int64_t a = Submit(1, "val", kNoon, limits);
  Submit(1, "val", kNoon, limits);
  EXPECT_EQ(Submit(1, "val", kNoon, limits), 0);
  EXPECT_EQ(last_.refusal, EnqueueOutcome::Refusal::kConcurrentJobs);
  ASSERT_TRUE(ClaimNextJob(*db_, "w", kNoon, {})->has_value());
  EXPECT_EQ(Submit(1, "val", kNoon, limits), 0);  // running still counts
  ASSERT_TRUE(RecordResult(*db_, a, "w", {"{}", "", std::nullopt}, kNoon).ok());
  EXPECT_NE(Submit(1, "val", kNoon, limits), 0);
}

// Parallel uploads of one user over separate connections: the quota check and the insert
// share one transaction, so exactly the quota is accepted.
TEST_P(JobQueueTest, ParallelUploadsNeverExceedTheDailyTestQuota) {
  const SubmissionLimits limits{3, 100};
  std::atomic<int> accepted{0};
  std::atomic<int> refused{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      Expected<sql::Database> db = OpenLeaderboardDatabase(database_);
      ASSERT_TRUE(db.ok()) << db.message();
      for (int i = 0; i < 3; ++i) {
        NewSubmission s;
        s.user_id = 1;
        s.split = "test";
        s.method = "m";
        s.content_sha256 = std::string(64, 'b');
        s.file_name = "pred.txt";
        s.validation_json = "{}";
        Expected<EnqueueOutcome> outcome = EnqueueSubmission(*db, s, kNoon, limits);
        ASSERT_TRUE(outcome.ok()) << outcome.message();
        (outcome->id ? accepted : refused).fetch_add(1);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(accepted.load(), 3);
  EXPECT_EQ(refused.load(), 21);
}

RIO10_INSTANTIATE_BACKENDS(JobQueueTest);

}  // namespace
}  // namespace rio10
