#include "eval/formats/errors_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace rio10 {
namespace {

using ::testing::HasSubstr;

FrameErrors Row(const char* frame, double dt, double dr, double dcre) {
  return FrameErrors{ParseFrameId(frame).value(), dt, dr, dcre, std::nullopt};
}

TEST(ErrorsFile, ShortestRoundTripNumbersNotFixedDigits) {
  // 9 significant digits (printf %.9g) would lose the last digits of these values.
  const std::vector<FrameErrors> rows = {
      Row("seq01_02/frame-000000", 0.012345678901234567, 1.0000000000000002, 0.1),
      Row("seq01_02/frame-000001", 2, 0, std::nan(""))};
  const std::string text = FormatErrorsFile(rows);
  EXPECT_EQ(text,
            "seq01_02/frame-000000 0.012345678901234567 1.0000000000000002 0.1\n"
            "seq01_02/frame-000001 2 0 nan\n");
  const auto back = ParseErrorsFile(text, "errors.txt");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[0].dt_m, rows[0].dt_m);
  EXPECT_EQ((*back)[0].dr_deg, rows[0].dr_deg);
  EXPECT_TRUE(std::isnan((*back)[1].dcre));
}

TEST(ErrorsFile, HeaderCommentsAndProblemsByLine) {
  const auto headed =
      ParseErrorsFile("# official\nframe dt dr dcre\nseq01_02/frame-000003 0.1 2 0.3\n", "e.txt");
  ASSERT_TRUE(headed.ok()) << headed.message();
  EXPECT_EQ(headed->size(), 1u);
  EXPECT_THAT(ParseErrorsFile("seq01_02/frame-000003 0.1 2\n", "e.txt").message(),
              HasSubstr("e.txt:1: expected `frame_id dt dr dcre`, found 3 columns"));
  EXPECT_THAT(ParseErrorsFile("seq01_02/frame-000003 0.1 2 x\n", "e.txt").message(),
              HasSubstr("e.txt:1: not a number: 'x'"));
  EXPECT_THAT(ParseErrorsFile("seq01_02/frame-000003 0 0 0\nseq01_02/frame-000003 0 0 0\n", "e.txt")
                  .message(),
              HasSubstr("e.txt:2: frame seq01_02/frame-000003 listed twice (first on line 1)"));
  EXPECT_THAT(ParseErrorsFile("seq01_02/frame-000003 0 0 -0.5\n", "e.txt").message(),
              HasSubstr("e.txt:1: DCRE -0.5 is negative"));
  const auto unmeasured = ParseErrorsFile("seq01_02/frame-000003 0.1 2 -1\n", "e.txt");
  ASSERT_TRUE(unmeasured.ok()) << unmeasured.message();
  EXPECT_FALSE(DcreMeasured((*unmeasured)[0]));
}

}  // namespace
}  // namespace rio10
