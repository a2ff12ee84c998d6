#include "eval/formats/json_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

TEST(ReadJsonFile, ParsesAndNamesThePathOnErrors) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "ok.json", R"({"scans": [1, 2]})");
  const Expected<nlohmann::json> ok = ReadJsonFile(dir / "ok.json");
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ((*ok)["scans"].size(), 2u);
  testing::WriteTextFile(dir / "bad.json", "{\"scans\": [1,");
  EXPECT_THAT(ReadJsonFile(dir / "bad.json").message(),
              HasSubstr((dir / "bad.json").string() + ": not valid JSON"));
  EXPECT_THAT(ReadJsonFile(dir / "none.json").message(),
              HasSubstr((dir / "none.json").string() + ": cannot open"));
}

}  // namespace
}  // namespace rio10
