// The trial's reconstruction attack through the real service: a public test submission over
// 240 hidden frames with confidences 1..N and a known outcome per frame, scored by the
// Evaluate-backed scorer on a real socket, its answer read anonymously
// (GET /api/v1/submissions/ID) and attacked with tests/testing/outcome_attack.h. On both
// database backends (tests/testing/postgres_cluster.h).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "eval/scoring/public_release.h"
#include "server/accounts.h"
#include "server/leaderboard_server.h"
#include "server/scoring.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/outcome_attack.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/running_server.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;

constexpr int kTestFrames = 240;
// See eval/scoring/evaluation_summary_test.cc: one group's spread at 100 frames.
constexpr double kChanceMargin = 0.05;

class PublicReleaseTest : public testing::BackendTest {
 protected:
  // The test world with seq01_03 grown to kTestFrames frames (all hidden ground truth).
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path());
    const DepthImage depth(54, 96, 2000);
    std::string test_gt = "# hidden test ground truth\n";
    world_.test_frames.clear();
    for (int i = 0; i < kTestFrames; ++i) {
      char frame[64];
      std::snprintf(frame, sizeof(frame), "seq01_03/frame-%06d", i);
      if (i >= 4) {
        testing::WriteDepthPngFixture(
            world_.data / "seq01" / (std::string(frame) + ".rendered.depth.png"), depth);
      }
      world_.test_frames.push_back(frame);
      test_gt += testing::PoseLine(frame, 3.0 + 0.01 * i, 2.0, 1.5);
    }
    testing::WriteTextFile(world_.hidden / "test_gt.txt", test_gt);
  }
  void TearDown() override { testing::StopServer(server_, thread_); }

  void StartServer(std::size_t min_frames) {
    ServerOptions options;
    options.data_root = world_.data;
    options.hidden_gt_dir = world_.hidden;
    options.db_path = database_;
    options.store_dir = dir_ / "store";
    options.port = 0;
    options.http_threads = 4;
    options.scoring_workers = 1;
    options.quiet = true;
    {
      Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
      ASSERT_TRUE(db.ok()) << db.message();
      token_ = AddUser(*db, "ann", 0)->token;
    }
    ScoringConfig scoring;
    scoring.data_root = world_.data;
    scoring.hidden_gt_dir = world_.hidden;
    scoring.quiet = true;
    scoring.test_release.min_frames = min_frames;
    Expected<Scorer> scorer = MakeEvaluationScorer(scoring);
    ASSERT_TRUE(scorer.ok()) << scorer.message();
    Expected<std::unique_ptr<LeaderboardServer>> server =
        LeaderboardServer::Start(options, *scorer);
    ASSERT_TRUE(server.ok()) << server.message();
    server_ = std::move(*server);
    testing::RunServerAndWait(*server_, thread_, client_, 20);
  }

  // The trial's file: frame i at confidence i + 1, 1 cm off its hidden pose when correct[i],
  // else 1 m off; the outcome of each frame follows a fixed pseudo-random pattern.
  std::string TrialFile() {
    std::string text;
    std::uint32_t state = 777;
    for (int i = 0; i < kTestFrames; ++i) {
      state = state * 1664525u + 1013904223u;
      const bool correct = (state >> 16) % 2 == 0;
      correct_.push_back(correct);
      char line[200];
      std::snprintf(line, sizeof(line), "%s 1 0 0 0 %.9f 2 1.5 %d\n", world_.test_frames[i].c_str(),
                    3.0 + 0.01 * i + (correct ? 0.01 : 1.0), i + 1);
      text += line;
      attacked_.push_back({"seq01", "seq01_03", static_cast<double>(i + 1)});
    }
    return text;
  }

  // Uploads the trial file as a public test submission and returns its anonymous answer.
  Json SubmitAndReadAnonymously() {
    const httplib::Headers bearer = {{"Authorization", "Bearer " + token_}};
    httplib::MultipartFormDataItems items = {{"file", TrialFile(), "pred.txt", "text/plain"},
                                             {"method", "trial", "", ""},
                                             {"split", "test", "", ""},
                                             {"public", "true", "", ""}};
    auto accepted = client_->Post("/api/v1/submissions", bearer, items);
    EXPECT_TRUE(accepted && accepted->status == 202) << (accepted ? accepted->body : "");
    if (!accepted) return nullptr;
    const std::string path =
        "/api/v1/submissions/" + std::to_string(Json::parse(accepted->body).value("id", 0));
    for (int i = 0; i < 400; ++i) {
      auto res = client_->Get(path, bearer);
      if (res && Json::parse(res->body, nullptr, false).value("status", "") == "finished") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    auto anonymous = client_->Get(path);
    EXPECT_TRUE(anonymous && anonymous->status == 200);
    if (!anonymous) return nullptr;
    return Json::parse(anonymous->body, nullptr, false);
  }

  testing::TestWorld world_;
  std::string token_;
  std::vector<bool> correct_;
  std::vector<testing::AttackedFrame> attacked_;
  std::unique_ptr<LeaderboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_P(PublicReleaseTest, TheTrialAttackOnAPublicTestSubmissionIsNoBetterThanChance) {
  StartServer(kPublicReleaseMinFrames);
  Json answer = SubmitAndReadAnonymously();
  ASSERT_EQ(answer.value("status", ""), "finished") << answer.dump();
  Json summary = answer["summary"];  // copies: a missing key reads as null
  const testing::AttackOutcome outcome = testing::ReconstructOutcomes(summary, attacked_, correct_);
  EXPECT_GE(outcome.smallest_group, kPublicReleaseMinFrames);
  EXPECT_LE(outcome.accuracy, outcome.baseline + kChanceMargin)
      << "baseline " << outcome.baseline << " accuracy " << outcome.accuracy;
  EXPECT_EQ(summary["release"]["min_frames"], 100);
  Json confidence = summary["confidence"];
  EXPECT_EQ(confidence["min_frames_per_step"], 100);
  // 240 frames: steps of 100 and 140; none of fewer than 100 frames.
  EXPECT_EQ(confidence["recall"].size(), 3u);
  for (std::size_t k = 1; k < confidence["recall"].size(); ++k) {
    const double frames =
        (confidence["recall"][k].get<double>() - confidence["recall"][k - 1].get<double>()) *
        kTestFrames;
    EXPECT_GE(frames, 100 - 1e-9) << "step " << k;
  }
  // The summary text says how the curve was cut.
  EXPECT_NE(answer["summary_text"].get<std::string>().find("buckets of at least 100 frames"),
            std::string::npos);
}

// The same attack where every point is published (as `rio10 eval` writes it): the channel and
// the attacker are real, so the test above can fail.
TEST_P(PublicReleaseTest, TheSameAttackRecoversEveryFrameFromAFullResolutionCurve) {
  StartServer(1);
  const Json answer = SubmitAndReadAnonymously();
  ASSERT_EQ(answer.value("status", ""), "finished") << answer.dump();
  const testing::AttackOutcome outcome =
      testing::ReconstructOutcomes(answer["summary"], attacked_, correct_);
  EXPECT_EQ(outcome.accuracy, 1.0);
  EXPECT_LT(outcome.baseline, 0.6);
}

RIO10_INSTANTIATE_BACKENDS(PublicReleaseTest);

}  // namespace
}  // namespace rio10
