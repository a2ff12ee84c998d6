// The convention hints of uploads over a real socket on 127.0.0.1: files converted from the
// world's own ground truth (quaternions as qx qy qz qw, poses world-to-camera) are accepted and
// their hint is stored with the submission (`validation.problems`, what the submission's page
// shows), on val with numbers and on test (hidden ground truth) without; correct files raise
// nothing. On both database backends (tests/testing/postgres_cluster.h).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "server/accounts.h"
#include "server/leaderboard_server.h"
#include "submissions/leaderboard_db.h"
#include "tests/testing/backend_test.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/running_server.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

#include "server/http.h"

namespace rio10 {
namespace {

using Json = nlohmann::json;
using testing::PoseMistake;

Expected<JobResult> NoScore(const ClaimedJob&, const std::string&) {
  JobResult result;
  result.summary_json = Json{{"metrics", Json::object()}}.dump();
  return result;
}

class ConventionHintsServerTest : public testing::BackendTest {
 protected:
  void SetUp() override {
    BackendTest::SetUp();
    if (IsSkipped()) return;
    world_ = testing::WriteTestWorld(dir_.path(), 6);
    ServerOptions options;
    options.data_root = world_.data;
    options.hidden_gt_dir = world_.hidden;
    options.db_path = database_;
    options.store_dir = dir_ / "store";
    options.port = 0;
    options.scoring_workers = 0;
    options.limits = {20, 20};
    options.quiet = true;
    Expected<sql::Database> db = OpenLeaderboardDatabase(options.db_path);
    ASSERT_TRUE(db.ok()) << db.message();
    Expected<NewToken> ann = AddUser(*db, "ann", 0);
    ASSERT_TRUE(ann.ok());
    token_ = ann->token;
    Expected<std::unique_ptr<LeaderboardServer>> server =
        LeaderboardServer::Start(options, NoScore);
    ASSERT_TRUE(server.ok()) << server.message();
    server_ = std::move(*server);
    testing::RunServerAndWait(*server_, thread_, client_, 60);
  }
  void TearDown() override { testing::StopServer(server_, thread_); }

  // Uploads `file`; returns the submission as its owner reads it back.
  Json UploadAndRead(const std::string& file, const std::string& split) {
    const httplib::MultipartFormDataItems items = {{"file", file, "pred.txt", "text/plain"},
                                                   {"method", "M", "", ""},
                                                   {"split", split, "", ""}};
    const httplib::Headers auth = {{"Authorization", "Bearer " + token_}};
    auto res = client_->Post("/api/v1/submissions", auth, items);
    EXPECT_TRUE(res && res->status == 202) << (res ? res->body : "no answer");
    if (!res || res->status != 202) return {};
    const std::int64_t id = Json::parse(res->body)["id"].get<std::int64_t>();
    auto read = client_->Get("/api/v1/submissions/" + std::to_string(id), auth);
    EXPECT_TRUE(read && read->status == 200);
    return read ? Json::parse(read->body) : Json();
  }

  static std::vector<std::string> Codes(const Json& submission) {
    std::vector<std::string> codes;
    for (const auto& p : submission["validation"]["problems"]) codes.push_back(p["code"]);
    return codes;
  }

  testing::TestWorld world_;
  std::string token_;
  std::unique_ptr<LeaderboardServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_P(ConventionHintsServerTest, ValAndTestUploadsStoreTheHint) {
  const Json val_xyzw =
      UploadAndRead(testing::ValGroundTruthWith(world_, PoseMistake::kXyzwQuaternion), "val");
  EXPECT_EQ(Codes(val_xyzw), std::vector<std::string>{"quaternion-order"}) << val_xyzw.dump();
  EXPECT_NE(val_xyzw["validation"]["problems"][0]["message"].get<std::string>().find("180.0 deg"),
            std::string::npos);
  const Json test_inverted =
      UploadAndRead(testing::TestGroundTruthWith(world_, PoseMistake::kWorldToCamera), "test");
  EXPECT_EQ(Codes(test_inverted), std::vector<std::string>{"inverted-poses"});
  const Json test_xyzw =
      UploadAndRead(testing::TestGroundTruthWith(world_, PoseMistake::kXyzwQuaternion), "test");
  EXPECT_EQ(Codes(test_xyzw), std::vector<std::string>{"quaternion-order"});
  for (const Json& test : {test_inverted, test_xyzw}) {
    EXPECT_TRUE(test["validation"]["inversion_check"].is_null());
    EXPECT_TRUE(test["validation"]["quaternion_order_check"].is_null());
    for (const auto& p : test["validation"]["problems"]) {
      const std::string message = p["message"];
      EXPECT_EQ(message.find_first_of("0123456789"), std::string::npos) << message;
      const std::string hint = p["hint"];
      EXPECT_EQ(hint.find_first_of("0123456789"), std::string::npos) << hint;
    }
  }
  // Controls: correct files of both splits raise nothing.
  EXPECT_TRUE(Codes(UploadAndRead(testing::ValPrediction(world_, 0.0), "val")).empty());
  EXPECT_TRUE(
      Codes(UploadAndRead(testing::ReadTextFile(world_.hidden / "test_gt.txt"), "test")).empty());
}

RIO10_INSTANTIATE_BACKENDS(ConventionHintsServerTest);

}  // namespace
}  // namespace rio10
