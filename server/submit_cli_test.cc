// `rio10 admin` and `rio10 submit` against a real `rio10 serve` process (the real scorer on the
// tiny test world): a token printed once, an upload that shows the validation report, waits
// and prints the score table; a broken file's line-level report; gzip; the daily test quota;
// reset and disabled tokens (issue 8, items 2 and 7). On both database backends
// (tests/testing/postgres_cluster.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using testing::CliRun;
using Json = nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunRio10;

class SubmitCliTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    db_ = database_;
    world_ = testing::WriteTestWorld(dir_.path());
    std::filesystem::create_directories(dir_ / "store");
    const CliRun added = RunRio10(dir_.path(), {"admin", "--db", db_, "add-user", "ann"});
    ASSERT_EQ(added.exit_code, 0) << added.errors;
    EXPECT_THAT(added.errors, HasSubstr("shown once"));
    token_ = added.output.substr(0, added.output.find('\n'));
    ASSERT_EQ(token_.size(), 6u + 64u) << added.output;
    serve_ = std::make_unique<testing::ChildProcess>(
        std::vector<std::string>{
            "serve", "--data", world_.data.string(), "--hidden-gt", world_.hidden.string(), "--db",
            db_, "--store", (dir_ / "store").string(), "--port", "0", "--workers", "1", "--quiet"},
        dir_ / "serve");
    const std::string port = serve_->WaitForListeningPort(std::chrono::seconds(20));
    ASSERT_FALSE(port.empty()) << serve_->Stderr();
    url_ = "http://127.0.0.1:" + port;
  }

  CliRun Submit(const std::string& token, const std::string& file,
                std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"submit", "--server", url_, "--token", token};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back(file);
    return RunRio10(dir_.path(), args);
  }

  // GET /api/v1/submissions/ID as ann.
  Json Submission(std::int64_t id) {
    httplib::Client client(url_);
    const httplib::Result res = client.Get("/api/v1/submissions/" + std::to_string(id),
                                           {{"Authorization", "Bearer " + token_}});
    EXPECT_TRUE(res && res->status == 200);
    return res ? Json::parse(res->body, nullptr, false) : Json();
  }

  std::string WriteFile(const std::string& name, const std::string& text) {
    testing::WriteTextFile(dir_ / name, text);
    return (dir_ / name).string();
  }

  testing::TestWorld world_;
  std::string db_, token_, url_;
  std::unique_ptr<testing::ChildProcess> serve_;
};

TEST_P(SubmitCliTest, UploadsShowsTheReportWaitsAndPrintsTheTable) {
  const std::string pred = WriteFile("pred.txt", testing::ValPrediction(world_, 0.01));
  const CliRun run = Submit(token_, pred, {"--method", "CLI method", "--public"});
  ASSERT_EQ(run.exit_code, 0) << run.output << run.errors;
  EXPECT_THAT(run.output, HasSubstr("pred.txt"));  // the validation report
  EXPECT_THAT(run.output, HasSubstr("accepted as submission 1"));
  EXPECT_THAT(run.errors, HasSubstr("status: finished"));
  // The summary table of the real scorer (summary.txt): its header and the per-scene rows.
  EXPECT_THAT(run.output, HasSubstr("e_f(.15)")) << run.output;
  EXPECT_THAT(run.output, HasSubstr("Per scene")) << run.output;
}

// Issue 12, item 2: the validation hint says "--convention world-to-camera", and submit takes
// it. The same poses written world-to-camera score exactly like the camera-to-world file.
TEST_P(SubmitCliTest, AWorldToCameraFileWithItsConventionScoresLikeTheCameraToWorldFile) {
  const std::string text = testing::ValPrediction(world_, 0.01);
  // Same file name in two folders: the summary text names the file.
  std::filesystem::create_directories(dir_ / "c2w");
  std::filesystem::create_directories(dir_ / "w2c");
  const std::string c2w = WriteFile("c2w/pred.txt", text);
  const std::string w2c = WriteFile(
      "w2c/pred.txt",
      FormatPoseFile(ParsePoseFile(text, "pred.txt").records, PoseConvention::kWorldToCamera));
  const CliRun plain = Submit(token_, c2w, {"--method", "C2W"});
  ASSERT_EQ(plain.exit_code, 0) << plain.output << plain.errors;
  const CliRun inverted =
      Submit(token_, w2c, {"--method", "W2C", "--convention", "world-to-camera"});
  ASSERT_EQ(inverted.exit_code, 0) << inverted.output << inverted.errors;
  EXPECT_THAT(inverted.errors, HasSubstr("status: finished"));
  const Json first = Submission(1);
  const Json second = Submission(2);
  EXPECT_EQ(first["convention"], "camera-to-world");
  EXPECT_EQ(second["convention"], "world-to-camera");
  ASSERT_TRUE(first["metrics"].is_object()) << first.dump();
  ASSERT_EQ(first["metrics"].size(), second["metrics"].size());
  for (const auto& [key, value] : first["metrics"].items()) {
    if (value.is_number()) {
      EXPECT_NEAR(value.get<double>(), second["metrics"][key].get<double>(), 1e-9) << key;
    } else {
      EXPECT_EQ(value, second["metrics"][key]) << key;
    }
  }
  EXPECT_EQ(first["summary_text"], second["summary_text"]);
}

TEST_P(SubmitCliTest, AnUnknownConventionExits2ListingTheNames) {
  const std::string pred = WriteFile("pred.txt", testing::ValPrediction(world_, 0.01));
  const CliRun run = Submit(token_, pred, {"--method", "M", "--convention", "cam2world"});
  EXPECT_EQ(run.exit_code, 2);
  for (const char* name : {"cam2world", "camera-to-world", "world-to-camera", "kapture"}) {
    EXPECT_THAT(run.errors, HasSubstr(name));
  }
  EXPECT_THAT(run.output, Not(HasSubstr("accepted")));
  const CliRun help = RunRio10(dir_.path(), {"submit", "--help"});
  EXPECT_THAT(help.output, HasSubstr("--convention"));
}

TEST_P(SubmitCliTest, ABrokenFileShowsTheLineLevelReportAndFails) {
  const std::string bad = WriteFile(
      "bad.txt", testing::ValPrediction(world_, 0.0) + "seq01_02/frame-000009 1 0 0 0 x 0 0\n");
  const CliRun run = Submit(token_, bad, {"--method", "Broken"});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.errors, HasSubstr("refused (HTTP 422)"));
  EXPECT_THAT(run.output, HasSubstr("bad.txt:5:")) << run.output;
  EXPECT_THAT(run.output, Not(HasSubstr("accepted")));
}

TEST_P(SubmitCliTest, GzipTestUploadsAndTheDailyQuota) {
  const std::string text = testing::TestPrediction(world_);
  const std::string gz = Gzip(text);
  const std::string file = WriteFile("test.txt.gz", gz);
  for (int i = 0; i < 3; ++i) {
    const CliRun run = Submit(token_, file, {"--split", "test", "--method", "T"});
    EXPECT_EQ(run.exit_code, 0) << run.output << run.errors;
    EXPECT_THAT(run.errors, HasSubstr("status: finished"));
  }
  const CliRun refused = Submit(token_, file, {"--split", "test", "--method", "T", "--no-wait"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.errors, HasSubstr("refused (HTTP 429)"));
  EXPECT_THAT(refused.errors, HasSubstr("test submissions for today"));
}

TEST_P(SubmitCliTest, ResetAndDisabledTokensAreRefused) {
  const std::string pred = WriteFile("pred.txt", testing::ValPrediction(world_, 0.01));
  const CliRun reset = RunRio10(dir_.path(), {"admin", "--db", db_, "reset-token", "ann"});
  ASSERT_EQ(reset.exit_code, 0) << reset.errors;
  const std::string fresh = reset.output.substr(0, reset.output.find('\n'));
  const CliRun old = Submit(token_, pred, {"--method", "M", "--no-wait"});
  EXPECT_EQ(old.exit_code, 1);
  EXPECT_THAT(old.errors, HasSubstr("HTTP 401"));
  EXPECT_EQ(Submit(fresh, pred, {"--method", "M", "--no-wait"}).exit_code, 0);
  ASSERT_EQ(RunRio10(dir_.path(), {"admin", "--db", db_, "disable", "ann"}).exit_code, 0);
  const CliRun disabled = Submit(fresh, pred, {"--method", "M", "--no-wait"});
  EXPECT_EQ(disabled.exit_code, 1);
  EXPECT_THAT(disabled.errors, HasSubstr("HTTP 401"));
  const CliRun list = RunRio10(dir_.path(), {"admin", "--db", db_, "list"});
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_THAT(list.output, HasSubstr("disabled"));
  EXPECT_THAT(list.output, Not(HasSubstr(fresh)));  // tokens are never shown again
}

RIO10_INSTANTIATE_BACKENDS(SubmitCliTest);

}  // namespace
}  // namespace rio10
