// The dataset fingerprint on the test world (tests/testing/test_world.h): a copy in another
// folder matches; one changed byte of one depth PNG (same size), a missing or an extra frame,
// other hidden ground truth do not, and the difference is named; a depth store packed from
// the same PNGs matches the PNGs, one packed from other depth maps does not; the cache of
// checksums is used for unchanged files and ignored for rewritten ones. End to end: a `rio10
// worker` with a changed depth map refuses to start beside `rio10 serve`, naming the sequence.
#include "server/dataset_fingerprint.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "eval/dataset/depth_store.h"
#include "metrics/base/file_io.h"
#include "server/http.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using std::chrono::seconds;

class DatasetFingerprintTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = testing::WriteTestWorld(dir_ / "a");
    cache_ = dir_ / "cache";
  }

  // A copy of the test world (data and hidden ground truth) in another folder.
  testing::TestWorld Copy(const std::string& name) {
    testing::TestWorld copy = world_;
    copy.data = dir_ / name / "data";
    copy.hidden = dir_ / name / "hidden";
    fs::create_directories(dir_ / name);
    fs::copy(world_.data, copy.data, fs::copy_options::recursive);
    fs::copy(world_.hidden, copy.hidden, fs::copy_options::recursive);
    return copy;
  }

  std::string Fingerprint(const testing::TestWorld& world, FingerprintOptions options = {}) {
    if (options.cache_dir.empty()) options.cache_dir = cache_;
    Expected<Dataset> dataset = Dataset::Open(world.data);
    EXPECT_TRUE(dataset.ok()) << dataset.message();
    if (!dataset.ok()) return "";
    Expected<std::string> fingerprint = DatasetFingerprint(*dataset, world.hidden, options);
    EXPECT_TRUE(fingerprint.ok()) << fingerprint.message();
    return fingerprint.ok() ? *fingerprint : "";
  }

  static fs::path ValDepth(const testing::TestWorld& world, int frame) {
    char name[64];
    std::snprintf(name, sizeof(name), "frame-%06d.rendered.depth.png", frame);
    return world.data / "seq01" / "seq01_02" / name;
  }

  testing::TempDir dir_;
  testing::TestWorld world_;
  fs::path cache_;
};

// One byte of the compressed pixel data flipped: the file keeps its size.
void FlipOneByteOfThePixels(const fs::path& png) {
  std::string bytes = *ReadFile(png);
  const std::size_t idat = bytes.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  bytes[idat + 4 + 10] = static_cast<char>(bytes[idat + 4 + 10] ^ 0x01);
  const std::uintmax_t size_before = fs::file_size(png);
  ASSERT_TRUE(WriteFileAtomically(png, bytes).ok());
  ASSERT_EQ(fs::file_size(png), size_before);
}

// Runs `rio10 ARGS` (a worker that should refuse to start) for at most 30 s: its stderr, with a
// failure when it was still running (it would have claimed jobs).
std::string StderrOfARefusedWorker(const std::vector<std::string>& args, const fs::path& log) {
  testing::ChildProcess worker(args, log);
  (void)worker.WaitForOutput("x^", seconds(30));  // never matches: returns when it exits
  EXPECT_FALSE(worker.running()) << "the worker started: " << worker.Stderr();
  return worker.Stderr();
}

TEST_F(DatasetFingerprintTest, TheSameDatasetInAnotherFolderMatches) {
  const testing::TestWorld copy = Copy("b");
  const std::string here = Fingerprint(world_), there = Fingerprint(copy);
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(here, there);
  EXPECT_EQ(FingerprintDifferences(here, there), "");
  // It names every sequence of both splits and both hidden files.
  EXPECT_NE(here.find("val seq01_02 frames=4 "), std::string::npos) << here;
  EXPECT_NE(here.find("test seq01_03 frames=4 "), std::string::npos) << here;
  EXPECT_NE(here.find("hidden test_gt.txt "), std::string::npos) << here;
  // Without a cache the result is the same.
  FingerprintOptions uncached;
  uncached.cache_dir = dir_ / "other-cache";
  EXPECT_EQ(Fingerprint(copy, uncached), here);
}

TEST_F(DatasetFingerprintTest, OneChangedByteOfOneDepthMapIsRefusedAndNamed) {
  const testing::TestWorld copy = Copy("b");
  FlipOneByteOfThePixels(ValDepth(copy, 2));
  const std::string here = Fingerprint(copy), there = Fingerprint(world_);
  EXPECT_NE(here, there);
  const std::string why = FingerprintDifferences(here, there);
  EXPECT_NE(why.find("val seq01_02"), std::string::npos) << why;
  EXPECT_EQ(why.find("seq01_03"), std::string::npos) << why;
}

TEST_F(DatasetFingerprintTest, OneChangedDepthValueIsRefusedAndNamed) {
  const testing::TestWorld copy = Copy("b");
  DepthImage depth(54, 96, 2000);
  depth.at(20, 30) = 2001;
  testing::WriteDepthPngFixture(ValDepth(copy, 1), depth);
  const std::string why = FingerprintDifferences(Fingerprint(copy), Fingerprint(world_));
  EXPECT_EQ(why, "val seq01_02: depth maps differ");
}

TEST_F(DatasetFingerprintTest, AMissingOrAnExtraFrameIsRefusedAndNamed) {
  const testing::TestWorld missing = Copy("missing");
  for (const char* suffix : {".rendered.depth.png", ".pose.txt", ".color.jpg"}) {
    fs::remove(missing.data / "seq01" / "seq01_02" / (std::string("frame-000003") + suffix));
  }
  EXPECT_EQ(FingerprintDifferences(Fingerprint(missing), Fingerprint(world_)),
            "val seq01_02: 3 frames here, 4 there");

  const testing::TestWorld extra = Copy("extra");
  const fs::path test_dir = extra.data / "seq01" / "seq01_03";
  fs::copy_file(test_dir / "frame-000000.rendered.depth.png",
                test_dir / "frame-000004.rendered.depth.png");
  EXPECT_EQ(FingerprintDifferences(Fingerprint(extra), Fingerprint(world_)),
            "test seq01_03: 5 frames here, 4 there");

  // A frame whose depth map alone is gone is still a frame of the split.
  const testing::TestWorld no_depth = Copy("no-depth");
  fs::remove(ValDepth(no_depth, 0));
  EXPECT_EQ(FingerprintDifferences(Fingerprint(no_depth), Fingerprint(world_)),
            "val seq01_02: 1 depth maps missing or unreadable here, 0 there");
}

TEST_F(DatasetFingerprintTest, OtherGroundTruthOrIntrinsicsAreRefusedAndNamed) {
  const testing::TestWorld copy = Copy("b");
  testing::WriteTextFile(copy.hidden / "test_gt.txt", "# another ground truth\n");
  EXPECT_EQ(FingerprintDifferences(Fingerprint(copy), Fingerprint(world_)), "test_gt.txt differs");
  const testing::TestWorld intrinsics = Copy("c");
  testing::WriteTextFile(intrinsics.data / "intrinsics.txt", "seq01_02 501 500 270 480\n");
  EXPECT_EQ(FingerprintDifferences(Fingerprint(intrinsics), Fingerprint(world_)),
            "intrinsics.txt differs");
  // Without val_gt.txt the val pose.txt files are the val ground truth.
  const testing::TestWorld poses = Copy("d");
  testing::WriteTextFile(poses.data / "seq01" / "seq01_02" / "frame-000001.pose.txt",
                         "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_EQ(FingerprintDifferences(Fingerprint(poses), Fingerprint(world_)),
            "val seq01_02: pose.txt files (the val ground truth) differ");
  testing::WriteTextFile(poses.hidden / "val_gt.txt", "# val truth\n");
  EXPECT_EQ(Fingerprint(poses).find("poses="), std::string::npos);
}

TEST_F(DatasetFingerprintTest, ADepthStoreOfTheSameDepthMapsMatchesThePngs) {
  Expected<Dataset> dataset = Dataset::Open(world_.data);
  ASSERT_TRUE(dataset.ok());
  FingerprintOptions stores;
  stores.val_depth_store = dir_ / "val.depth";
  stores.test_depth_store = dir_ / "test.depth";
  for (const Split split : {Split::kVal, Split::kTest}) {
    PackDepthOptions pack;
    pack.split = split;
    ASSERT_TRUE(
        PackDepthStore(*dataset, pack,
                       split == Split::kVal ? *stores.val_depth_store : *stores.test_depth_store)
            .ok());
  }
  const std::string pngs = Fingerprint(world_);
  EXPECT_EQ(Fingerprint(world_, stores), pngs);

  // A store packed from other depth maps (one value changed) does not match the PNGs.
  const testing::TestWorld copy = Copy("b");
  DepthImage depth(54, 96, 2000);
  depth.at(3, 4) = 1999;
  testing::WriteDepthPngFixture(ValDepth(copy, 0), depth);
  Expected<Dataset> changed = Dataset::Open(copy.data);
  ASSERT_TRUE(changed.ok());
  FingerprintOptions other_store;
  other_store.val_depth_store = dir_ / "other-val.depth";
  ASSERT_TRUE(PackDepthStore(*changed, PackDepthOptions{}, *other_store.val_depth_store).ok());
  EXPECT_EQ(FingerprintDifferences(Fingerprint(world_, other_store), pngs),
            "val seq01_02: depth maps differ");

  // A store of the other split, or one lacking a frame of the split, is an error naming it.
  FingerprintOptions swapped;
  swapped.val_depth_store = stores.test_depth_store;
  Expected<std::string> wrong = DatasetFingerprint(*dataset, world_.hidden, swapped);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("holds the test split, not val"), std::string::npos)
      << wrong.message();
  FingerprintOptions partial;
  partial.val_depth_store = dir_ / "partial.depth";
  ASSERT_TRUE(WriteDepthStore(*partial.val_depth_store, Split::kVal, {FrameId{{1, 2}, 0}},
                              {DepthImage(54, 96, 2000)})
                  .ok());
  Expected<std::string> lacking = DatasetFingerprint(*dataset, world_.hidden, partial);
  ASSERT_FALSE(lacking.ok());
  EXPECT_NE(lacking.message().find("frame seq01_02/frame-000001 of the val split is not in"),
            std::string::npos)
      << lacking.message();
}

TEST_F(DatasetFingerprintTest, TheCacheServesUnchangedFilesAndNoticesRewrittenOnes) {
  // Files last written an hour ago: their checksums are cached for the next computation.
  const auto an_hour_ago = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (const auto& entry : fs::recursive_directory_iterator(world_.data)) {
    if (entry.is_regular_file()) fs::last_write_time(entry.path(), an_hour_ago);
  }
  const std::string first = Fingerprint(world_);
  EXPECT_TRUE(fs::exists(cache_ / "depth-checksums"));
  // Other bytes of the same size with the old mtime put back: the cache answers, so the
  // fingerprint does not change (what a start costs: no PNG is read again).
  const fs::path png = ValDepth(world_, 2);
  FlipOneByteOfThePixels(png);
  fs::last_write_time(png, an_hour_ago);
  EXPECT_EQ(Fingerprint(world_), first);
  // A real rewrite moves the mtime: that file is read again and the change is seen (the
  // flipped byte breaks the PNG).
  fs::last_write_time(png, fs::file_time_type::clock::now());
  EXPECT_EQ(FingerprintDifferences(Fingerprint(world_), first),
            "val seq01_02: 1 depth maps missing or unreadable here, 0 there");
}

TEST_F(DatasetFingerprintTest, AFingerprintOfAnOlderVersionAsksForARestartOfServe) {
  EXPECT_NE(FingerprintDifferences(Fingerprint(world_), "0123456789abcdef").find("restart"),
            std::string::npos);
}

// End to end with SQLite on one host: serve records its fingerprint, a worker whose copy has
// one flipped byte in one depth PNG refuses to start and says where; an exact copy starts.
TEST_F(DatasetFingerprintTest, AWorkerWithAChangedDepthMapRefusesToStart) {
  ::setenv("XDG_CACHE_HOME", (dir_ / "xdg").c_str(), 1);  // the processes' checksum cache
  const fs::path db = dir_ / "board.db", store = dir_ / "store";
  fs::create_directories(store);
  testing::ChildProcess serve(
      {"serve", "--data", world_.data.string(), "--hidden-gt", world_.hidden.string(), "--db",
       db.string(), "--store", store.string(), "--port", "0", "--workers", "0", "--quiet"},
      dir_ / "serve");
  ASSERT_FALSE(serve.WaitForListeningPort(seconds(30)).empty()) << serve.Stderr();
  const testing::TestWorld changed = Copy("changed");
  FlipOneByteOfThePixels(ValDepth(changed, 2));
  const std::string refused = StderrOfARefusedWorker(
      {"worker", "--db", db.string(), "--store", store.string(), "--data", changed.data.string(),
       "--hidden-gt", changed.hidden.string(), "--quiet"},
      dir_ / "refused");
  EXPECT_NE(refused.find("refusing to claim jobs"), std::string::npos) << refused;
  EXPECT_NE(refused.find("val seq01_02"), std::string::npos) << refused;

  const testing::TestWorld same = Copy("same");
  testing::ChildProcess worker({"worker", "--db", db.string(), "--store", store.string(), "--data",
                                same.data.string(), "--hidden-gt", same.hidden.string()},
                               dir_ / "worker");
  std::this_thread::sleep_for(seconds(2));
  EXPECT_TRUE(worker.running()) << worker.Stderr();
}

// A worker scoring from depth stores beside a serve that reads the PNGs: stores packed from the
// same PNGs are accepted and score uploads; a store packed from other depth maps is refused.
TEST_F(DatasetFingerprintTest, AWorkerWithDepthStoresOfOtherDepthMapsRefusesToStart) {
  ::setenv("XDG_CACHE_HOME", (dir_ / "xdg").c_str(), 1);
  const fs::path db = dir_ / "board.db", store = dir_ / "store";
  fs::create_directories(store);
  const testing::CliRun added =
      testing::RunRio10(dir_.path(), {"admin", "--db", db.string(), "add-user", "ann"});
  ASSERT_EQ(added.exit_code, 0) << added.errors;
  const std::string token = added.output.substr(0, added.output.find('\n'));
  testing::ChildProcess serve(
      {"serve", "--data", world_.data.string(), "--hidden-gt", world_.hidden.string(), "--db",
       db.string(), "--store", store.string(), "--port", "0", "--workers", "0", "--quiet"},
      dir_ / "serve");
  const std::string port = serve.WaitForListeningPort(seconds(30));
  ASSERT_FALSE(port.empty()) << serve.Stderr();

  const testing::TestWorld changed = Copy("changed");
  DepthImage depth(54, 96, 2000);
  depth.at(7, 8) = 2100;
  testing::WriteDepthPngFixture(ValDepth(changed, 3), depth);
  using Packed = std::pair<const testing::TestWorld*, const char*>;
  for (const auto& [world, name] : {Packed{&world_, "same"}, Packed{&changed, "other"}}) {
    Expected<Dataset> dataset = Dataset::Open(world->data);
    ASSERT_TRUE(dataset.ok());
    for (const Split split : {Split::kVal, Split::kTest}) {
      PackDepthOptions pack;
      pack.split = split;
      const fs::path out =
          dir_ / (std::string(name) + "-" + std::string(SplitName(split)) + ".depth");
      ASSERT_TRUE(PackDepthStore(*dataset, pack, out).ok());
    }
  }
  const auto worker_args = [&](const std::string& stores) {
    return std::vector<std::string>{"worker",
                                    "--db",
                                    db.string(),
                                    "--store",
                                    store.string(),
                                    "--data",
                                    world_.data.string(),
                                    "--hidden-gt",
                                    world_.hidden.string(),
                                    "--depth-store",
                                    (dir_ / (stores + "-val.depth")).string(),
                                    "--depth-store",
                                    (dir_ / (stores + "-test.depth")).string()};
  };
  std::vector<std::string> refused_args = worker_args("other");
  refused_args.push_back("--quiet");
  const std::string refused = StderrOfARefusedWorker(refused_args, dir_ / "refused");
  EXPECT_NE(refused.find("val seq01_02: depth maps differ"), std::string::npos) << refused;

  testing::ChildProcess worker(worker_args("same"), dir_ / "worker");
  httplib::Client client("127.0.0.1", std::stoi(port));
  client.set_read_timeout(30, 0);
  const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
  httplib::MultipartFormDataItems items = {
      {"file", testing::ValPrediction(world_, 0.01), "pred.txt", "text/plain"},
      {"method", "stored depth", "", ""},
      {"split", "val", "", ""}};
  auto uploaded = client.Post("/api/v1/submissions", auth, items);
  ASSERT_TRUE(uploaded);
  ASSERT_EQ(uploaded->status, 202) << uploaded->body;
  const std::string url = nlohmann::json::parse(uploaded->body)["url"];
  std::string status;
  for (int i = 0; i < 300 && status != "finished" && status != "failed"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto res = client.Get(url, auth);
    if (res && res->status == 200) status = nlohmann::json::parse(res->body).value("status", "");
  }
  EXPECT_EQ(status, "finished") << worker.Stderr();
  EXPECT_TRUE(worker.running()) << worker.Stderr();
}

}  // namespace
}  // namespace rio10
