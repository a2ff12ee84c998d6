// The board query and the submission reads over a real database (an SQLite file and a fresh
// PostgreSQL database) filled through the job queue (enqueue, claim, record): ordering by each
// metric, best entry per user and method, ties, and what is left out (private, unfinished,
// deleted, other split, test errors).
#include "server/leaderboard_query.h"

#include <gtest/gtest.h>

#include "submissions/job_queue.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/leaderboard_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
constexpr std::int64_t kNow = 1'700'000'000;

class LeaderboardQueryTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    Expected<sql::Database> db = testing::OpenLeaderboardWithUsers(database_);
    ASSERT_TRUE(db.ok()) << db.message();
    db_.emplace(std::move(*db));
  }

  std::int64_t Queue(std::int64_t user, const std::string& split, const std::string& method,
                     bool is_public) {
    NewSubmission s;
    s.user_id = user;
    s.split = split;
    s.method = method;
    s.is_public = is_public;
    s.content_sha256 = std::string(64, 'a');
    s.file_name = "pred.txt";
    s.validation_json = R"({"usable": true})";
    Expected<EnqueueOutcome> outcome = EnqueueSubmission(*db_, s, kNow, {100, 100});
    EXPECT_TRUE(outcome.ok() && outcome->id) << (outcome.ok() ? outcome->message : "");
    return outcome.ok() ? outcome->id.value_or(0) : 0;
  }

  // A finished submission with e_a = score and median_dt_m = 1 - score (no metrics: nullopt).
  std::int64_t Finished(std::int64_t user, const std::string& split, const std::string& method,
                        bool is_public, std::optional<double> score) {
    const std::int64_t id = Queue(user, split, method, is_public);
    Expected<std::optional<ClaimedJob>> job = ClaimNextJob(*db_, "w", kNow, {});
    EXPECT_TRUE(job.ok() && job->has_value() && (*job)->submission_id == id);
    Json metrics = Json::object();
    if (score) metrics = {{"e_a_0.05m_5deg", *score}, {"median_dt_m", 1 - *score}};
    JobResult result;
    result.summary_json =
        Json{{"metrics", metrics}, {"filters", {{"f1", 0.5}}}, {"curves", {{"dt", {1, 2, 3}}}}}
            .dump();
    result.summary_text = "table\n";
    result.errors_text = "seq01_02/frame-000000 0.01 0.5 0.02\n";
    EXPECT_TRUE(RecordResult(*db_, id, "w", result, kNow + 1).ok());
    return id;
  }

  Json Board(const std::string& split, const std::string& sort = "e_a_0.05m_5deg") {
    const LeaderboardMetric* metric = FindLeaderboardMetric(sort);
    EXPECT_NE(metric, nullptr);
    Expected<Json> board = BuildLeaderboard(*db_, split, *metric);
    EXPECT_TRUE(board.ok()) << board.message();
    return board.ok() ? *board : Json();
  }

  static std::vector<std::int64_t> Ids(const Json& board) {
    std::vector<std::int64_t> ids;
    for (const Json& entry : board["entries"]) ids.push_back(entry["id"].get<std::int64_t>());
    return ids;
  }

  std::optional<sql::Database> db_;
};

TEST_P(LeaderboardQueryTest, RanksByTheSortMetricInItsDirection) {
  const std::int64_t low = Finished(1, "test", "A", true, 0.2);
  const std::int64_t high = Finished(2, "test", "B", true, 0.9);
  const std::int64_t mid = Finished(1, "test", "C", true, 0.5);
  const Json board = Board("test");
  EXPECT_EQ(board["split"], "test");
  EXPECT_EQ(board["sort"], "e_a_0.05m_5deg");
  EXPECT_EQ(board["metrics"].size(), LeaderboardMetrics().size());
  EXPECT_EQ(Ids(board), (std::vector<std::int64_t>{high, mid, low}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(board["entries"][i]["rank"], i + 1);
  // median_dt_m = 1 - score: lower is better, the same order.
  EXPECT_EQ(Ids(Board("test", "median_dt_m")), (std::vector<std::int64_t>{high, mid, low}));
}

TEST_P(LeaderboardQueryTest, KeepsTheBestEntryPerUserAndMethodAndTheEarlierOnTies) {
  (void)Finished(1, "test", "A", true, 0.4);
  const std::int64_t better = Finished(1, "test", "A", true, 0.6);
  (void)Finished(1, "test", "A", true, 0.5);
  const std::int64_t ben_same_name = Finished(2, "test", "A", true, 0.6);
  EXPECT_EQ(Ids(Board("test")), (std::vector<std::int64_t>{better, ben_same_name}));
  // By median_dt_m (1 - score, lower is better) the same entries win.
  EXPECT_EQ(Ids(Board("test", "median_dt_m")), (std::vector<std::int64_t>{better, ben_same_name}));
}

TEST_P(LeaderboardQueryTest, EntriesWithoutTheSortMetricGoLast) {
  const std::int64_t none = Finished(1, "test", "A", true, std::nullopt);
  const std::int64_t some = Finished(2, "test", "B", true, 0.1);
  EXPECT_EQ(Ids(Board("test")), (std::vector<std::int64_t>{some, none}));
  EXPECT_TRUE(Board("test")["entries"][1]["metrics"].empty());
}

TEST_P(LeaderboardQueryTest, OnlyPublicFinishedUndeletedEntriesOfTheSplit) {
  const std::int64_t shown = Finished(1, "test", "Shown", true, 0.3);
  (void)Finished(1, "test", "Private", false, 0.9);
  (void)Finished(2, "val", "Other split", true, 0.9);
  const std::int64_t deleted = Finished(2, "test", "Deleted", true, 0.8);
  ASSERT_TRUE(DeleteSubmission(*db_, deleted, kNow + 2).ok());
  const std::int64_t failed = Queue(1, "test", "Failed", true);
  Expected<std::optional<ClaimedJob>> claimed = ClaimNextJob(*db_, "w", kNow, {});
  ASSERT_TRUE(claimed.ok() && claimed->has_value() && (*claimed)->submission_id == failed);
  ASSERT_TRUE(FailJob(*db_, failed, "broken", kNow).ok());
  (void)Queue(2, "test", "Queued", true);
  EXPECT_EQ(Ids(Board("test")), (std::vector<std::int64_t>{shown}));
  EXPECT_EQ(Board("val")["entries"].size(), 1u);
  // Made private by its owner: gone from the board.
  MetadataPatch patch;
  patch.is_public = false;
  ASSERT_TRUE(UpdateSubmissionMetadata(*db_, shown, patch).ok());
  EXPECT_TRUE(Board("test")["entries"].empty());
}

TEST_P(LeaderboardQueryTest, AnEntryCarriesMetadataMetricsAndFiltersOnly) {
  const std::int64_t id = Finished(1, "test", "A", true, 0.7);
  MetadataPatch patch;
  patch.description = "what it does";
  patch.paper_url = "https://a.org/paper";
  ASSERT_TRUE(UpdateSubmissionMetadata(*db_, id, patch).ok());
  const Json entry = Board("test")["entries"][0];
  EXPECT_EQ(entry["user"], "ann");
  EXPECT_EQ(entry["method"], "A");
  EXPECT_EQ(entry["description"], "what it does");
  EXPECT_EQ(entry["paper_url"], "https://a.org/paper");
  EXPECT_DOUBLE_EQ(entry["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.7);
  EXPECT_EQ(entry["filters"], (Json{{"f1", 0.5}}));
  for (const char* hidden : {"content_sha256", "file_name", "attempts", "reason", "summary",
                             "curves", "validation", "summary_text"}) {
    EXPECT_FALSE(entry.contains(hidden)) << hidden;
  }
}

TEST_P(LeaderboardQueryTest, SubmissionReadsAndTheirJson) {
  const std::int64_t val = Finished(1, "val", "V", false, 0.5);
  const std::int64_t test = Finished(1, "test", "T", false, 0.5);
  Expected<std::optional<SubmissionRow>> row = LoadSubmission(*db_, val);
  ASSERT_TRUE(row.ok() && row->has_value());
  EXPECT_EQ((*row)->status, "finished");
  EXPECT_EQ((*row)->user_name, "ann");
  const Json brief = SubmissionToJson(**row, false);
  EXPECT_DOUBLE_EQ(brief["metrics"]["e_a_0.05m_5deg"].get<double>(), 0.5);
  EXPECT_FALSE(brief.contains("summary"));
  const Json detail = SubmissionToJson(**row, true);
  EXPECT_EQ(detail["curves"], (Json{{"dt", {1, 2, 3}}}));
  EXPECT_EQ(detail["validation"], (Json{{"usable", true}}));
  EXPECT_EQ(detail["summary_text"], "table\n");
  EXPECT_TRUE(detail["errors_available"].get<bool>());

  // Per-frame errors: val only, even when a test row has some stored.
  Expected<std::optional<std::string>> val_errors = LoadErrorsText(*db_, val);
  ASSERT_TRUE(val_errors.ok() && val_errors->has_value());
  EXPECT_NE((*val_errors)->find("seq01_02/frame-000000"), std::string::npos);
  Expected<std::optional<std::string>> test_errors = LoadErrorsText(*db_, test);
  ASSERT_TRUE(test_errors.ok());
  EXPECT_FALSE(test_errors->has_value());
  Expected<std::optional<SubmissionRow>> test_row = LoadSubmission(*db_, test);
  ASSERT_TRUE(test_row.ok() && test_row->has_value());
  EXPECT_FALSE(SubmissionToJson(**test_row, true)["errors_available"].get<bool>());

  Expected<std::vector<SubmissionRow>> mine = ListUserSubmissions(*db_, 1);
  ASSERT_TRUE(mine.ok());
  EXPECT_EQ(mine->size(), 2u);
  ASSERT_TRUE(DeleteSubmission(*db_, val, kNow + 5).ok());
  Expected<std::optional<SubmissionRow>> gone = LoadSubmission(*db_, val);
  ASSERT_TRUE(gone.ok());
  EXPECT_FALSE(gone->has_value());
  EXPECT_EQ(ListUserSubmissions(*db_, 1)->size(), 1u);
  EXPECT_TRUE(ListUserSubmissions(*db_, 2)->empty());
}

TEST_P(LeaderboardQueryTest, CountsPerStatusIncludeEveryStatus) {
  (void)Finished(1, "val", "V", true, 0.5);
  (void)Queue(2, "val", "Q", true);
  Expected<std::vector<std::pair<std::string, std::int64_t>>> counts =
      CountSubmissionsByStatus(*db_);
  ASSERT_TRUE(counts.ok());
  const std::vector<std::pair<std::string, std::int64_t>> expected = {
      {"queued", 1}, {"running", 0}, {"finished", 1}, {"failed", 0}};
  EXPECT_EQ(*counts, expected);
}

RIO10_INSTANTIATE_BACKENDS(LeaderboardQueryTest);

TEST(LeaderboardMetrics, KnowTheirKeysAndDirections) {
  ASSERT_NE(FindLeaderboardMetric("e_a_0.05m_5deg"), nullptr);
  EXPECT_TRUE(FindLeaderboardMetric("e_a_0.05m_5deg")->higher_is_better);
  EXPECT_FALSE(FindLeaderboardMetric("median_dr_deg")->higher_is_better);
  EXPECT_EQ(FindLeaderboardMetric("accuracy"), nullptr);
}

}  // namespace
}  // namespace rio10
