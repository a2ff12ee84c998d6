#include "eval/formats/stats_shard_file.h"

#include <gtest/gtest.h>

#include "eval/formats/stats_writer.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

StatsShardHeader Header() {
  StatsShardHeader header;
  header.index = 1;
  header.count = 3;
  header.begin = 4;
  header.end = 9;
  header.total = 14;
  header.first_frame = "seq01_02/frame-000004";
  header.last_frame = "seq01_03/frame-000001";
  header.inputs = {{"selection", "seq01_02 seq01_03"}, {"data", "xxh3 0011 (names and sizes)"}};
  header.fingerprint = "07fb9afadd338963";
  return header;
}

TEST(StatsShardFile, TheHeaderRoundTrips) {
  const std::string text = FormatStatsShardHeader(Header());
  EXPECT_EQ(text.substr(0, 45), "# rio10 stats shard: 1/3\n# frames: 4 9 of 14\n");
  EXPECT_EQ(StatsPreamble(text + StatsHeaderLine()), text);
  const StatsShardHeader back = ParseStatsShardHeader(text, "s.txt").value();
  EXPECT_EQ(back.index, 1);
  EXPECT_EQ(back.count, 3);
  EXPECT_EQ(back.begin, 4u);
  EXPECT_EQ(back.end, 9u);
  EXPECT_EQ(back.total, 14u);
  EXPECT_EQ(back.last_frame, "seq01_03/frame-000001");
  EXPECT_EQ(back.inputs, Header().inputs);
  EXPECT_EQ(back.fingerprint, "07fb9afadd338963");
  EXPECT_EQ(FormatStatsShardHeader(back), text);
  // An empty shard writes '-' for its frames and reads back empty.
  StatsShardHeader empty = Header();
  empty.begin = empty.end = 4;
  empty.first_frame = empty.last_frame = "";
  EXPECT_EQ(ParseStatsShardHeader(FormatStatsShardHeader(empty), "e").value().first_frame, "");
}

TEST(StatsShardFile, BadHeadersAreNamedWithTheirLine) {
  const auto message = [](const std::string& text) {
    const auto parsed = ParseStatsShardHeader(text, "s.txt");
    return parsed.ok() ? std::string("accepted") : parsed.message();
  };
  const std::string good = FormatStatsShardHeader(Header());
  EXPECT_NE(message("# note: hello\n").find("not a shard file"), std::string::npos);
  EXPECT_NE(message("# rio10 stats shard: 3/3\n").find("s.txt:1: bad value '3/3'"),
            std::string::npos);
  std::string wide = good;
  wide.replace(wide.find("4 9 of 14"), 9, "4 19 of 14");
  EXPECT_NE(message(wide).find("s.txt:2: bad value '4 19 of 14'"), std::string::npos)
      << message(wide);
  EXPECT_NE(message("#no colon\n").find("s.txt:1: expected a shard header line"),
            std::string::npos);
  EXPECT_NE(message("# rio10 stats shard: 0/1\n").find("incomplete shard header"),
            std::string::npos);
}

TEST(StatsShardFile, ReadsHeaderAndRowsAndRefusesAPlainStatsFile) {
  testing::TempDir dir;
  const std::string row = "seq01_02/frame-000004\t0.0  1.0\t0.0\t0.0\t2718.62\t2.255\t80.104\n";
  testing::WriteTextFile(dir / "s.txt", FormatStatsShardHeader(Header()) + StatsHeaderLine() + row);
  const StatsShardFile file = ReadStatsShardFile(dir / "s.txt").value();
  EXPECT_EQ(file.header.count, 3);
  ASSERT_EQ(file.rows.size(), 1u);
  EXPECT_EQ(file.rows.begin()->second,
            "seq01_02/frame-000004\t0.0\t1.0\t0.0\t0.0\t2718.62\t2.255\t80.104\n");
  testing::WriteTextFile(dir / "plain.txt", StatsHeaderLine() + row);
  const auto plain = ReadStatsShardFile(dir / "plain.txt");
  ASSERT_FALSE(plain.ok());
  EXPECT_NE(plain.message().find("plain.txt: not a shard file"), std::string::npos)
      << plain.message();
}

}  // namespace
}  // namespace rio10
