#include "eval/formats/frame_id.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace rio10 {
namespace {

TEST(FrameId, ParsesAndFormatsRoundTrip) {
  const auto id = ParseFrameId("seq02_03/frame-000042");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->sequence.scene, 2);
  EXPECT_EQ(id->sequence.scan, 3);
  EXPECT_EQ(id->index, 42);
  EXPECT_EQ(id->ToString(), "seq02_03/frame-000042");
  EXPECT_EQ(id->FileStem(), "frame-000042");
}

TEST(FrameId, AcceptsExtremes) {
  EXPECT_EQ(ParseFrameId("seq99_99/frame-999999")->ToString(), "seq99_99/frame-999999");
  EXPECT_EQ(ParseFrameId("seq01_01/frame-000000")->index, 0);
}

TEST(FrameId, RejectsMalformedIdsWithAReason) {
  for (const char* bad : {"", "seq02_03", "seq2_03/frame-000001", "seq02_3/frame-000001",
                          "seq02-03/frame-000001", "seq02_03/frame-00001", "seq02_03/frame-0000001",
                          "seq02_03/frame_000001", "seq02_03/frame-00000a", "SEQ02_03/frame-000001",
                          "seq00_01/frame-000001", "seq01_00/frame-000001",
                          " seq02_03/frame-000001", "seq02_03/frame-000001 "}) {
    std::string why;
    EXPECT_FALSE(ParseFrameId(bad, &why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
}

TEST(FrameId, OrdersBySceneScanIndex) {
  std::vector<FrameId> ids = {*ParseFrameId("seq10_01/frame-000000"),
                              *ParseFrameId("seq02_03/frame-000010"),
                              *ParseFrameId("seq02_03/frame-000002"),
                              *ParseFrameId("seq02_01/frame-000500")};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids[0].ToString(), "seq02_01/frame-000500");
  EXPECT_EQ(ids[1].ToString(), "seq02_03/frame-000002");
  EXPECT_EQ(ids[3].ToString(), "seq10_01/frame-000000");
  EXPECT_LT(ids[1].Key(), ids[2].Key());
  EXPECT_LT(ids[2].Key(), ids[3].Key());
}

TEST(FrameId, FrameIndexOfFileName) {
  EXPECT_EQ(FrameIndexOfFileName("frame-000017.color.jpg"), 17);
  EXPECT_EQ(FrameIndexOfFileName("frame-000017.pose.txt"), 17);
  EXPECT_FALSE(FrameIndexOfFileName("frame-17.color.jpg"));
  EXPECT_FALSE(FrameIndexOfFileName("instances.txt"));
}

TEST(SequenceId, Parses) {
  EXPECT_EQ(ParseSequenceId("seq05_12")->scan, 12);
  EXPECT_FALSE(ParseSequenceId("seq05_12x"));
  EXPECT_EQ((SequenceId{3, 7}).ToString(), "seq03_07");
}

}  // namespace
}  // namespace rio10
