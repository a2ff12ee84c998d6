#include "metrics/base/text_parse.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace rio10 {
namespace {

using ::testing::ElementsAre;

TEST(LineCursor, SplitsLfAndCrlfAndCountsLines) {
  LineCursor lines("a b\r\n\nlast");
  std::string_view line;
  ASSERT_TRUE(lines.Next(line));
  EXPECT_EQ(line, "a b");
  ASSERT_TRUE(lines.Next(line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(lines.Next(line));
  EXPECT_EQ(line, "last");
  EXPECT_EQ(lines.line_number(), 3);
  EXPECT_FALSE(lines.Next(line));
  LineCursor empty("");
  EXPECT_FALSE(empty.Next(line));
  LineCursor one("x\n");
  EXPECT_TRUE(one.Next(line));
  EXPECT_FALSE(one.Next(line));
}

TEST(SplitBlanks, RunsOfSpacesAndTabsSeparateViewsIntoTheLine) {
  const std::string_view line = "  seq01_01/frame-000000\t 1.5  x\t";
  EXPECT_THAT(SplitBlanks(line), ElementsAre("seq01_01/frame-000000", "1.5", "x"));
  EXPECT_TRUE(SplitBlanks(" \t ").empty());
  std::vector<std::string_view> reused = {"old"};
  SplitBlanks("a", reused);
  EXPECT_THAT(reused, ElementsAre("a"));
  const std::string text = "x y";
  SplitBlanks(text, reused);
  EXPECT_EQ(reused[1].data(), text.data() + 2);  // views into the text, not copies
}

TEST(ParseDouble, WholeTokenLeadingPlusAndExponent) {
  EXPECT_EQ(ParseDouble("1.5e-3"), 1.5e-3);
  EXPECT_EQ(ParseDouble("+2"), 2.0);
  EXPECT_EQ(ParseDouble("-0.25"), -0.25);
  EXPECT_EQ(ParseDouble("0.1"), 0.1);  // correctly rounded, as strtod
  EXPECT_FALSE(ParseDouble("+-1"));
  EXPECT_FALSE(ParseDouble("++1"));
  EXPECT_FALSE(ParseDouble("+"));
  EXPECT_FALSE(ParseDouble(""));
  EXPECT_FALSE(ParseDouble("1.5x"));
  EXPECT_FALSE(ParseDouble("1,5"));
  EXPECT_FALSE(ParseDouble("0x1p3"));  // strtod would take hex floats; the formats do not
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
}

TEST(ParseDouble, OverflowIsOutOfRangeUnderflowIsTiny) {
  double value = 1;
  EXPECT_EQ(ParseDouble("1e400", value), NumberStatus::kOutOfRange);
  EXPECT_EQ(ParseDouble("-1e400", value), NumberStatus::kOutOfRange);
  EXPECT_EQ(ParseDouble("1e-400", value), NumberStatus::kOk);
  EXPECT_EQ(value, 0.0);
  EXPECT_EQ(ParseDouble("4e-320", value), NumberStatus::kOk);
  EXPECT_GT(value, 0.0);
  EXPECT_LT(value, std::numeric_limits<double>::min());
}

TEST(ParseDouble, IgnoresTheGlobalLocale) {
  const char* previous = std::setlocale(LC_NUMERIC, nullptr);
  const std::string saved = previous != nullptr ? previous : "C";
  bool comma_locale = false;
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "de_DE", "fr_FR.UTF-8"}) {
    if (std::setlocale(LC_NUMERIC, name) != nullptr) {
      comma_locale = std::strcmp(std::localeconv()->decimal_point, ",") == 0;
      break;
    }
  }
  EXPECT_EQ(ParseDouble("1.25"), 1.25);
  EXPECT_EQ(ParseDouble("1e-400").value_or(-1), 0.0);  // the strtod_l fallback, "C" rules
  EXPECT_FALSE(ParseDouble("1,25"));
  std::setlocale(LC_NUMERIC, saved.c_str());
  if (!comma_locale) GTEST_SKIP() << "no locale with a decimal comma installed";
}

TEST(ParseNonNegativeInt, DigitsOnlyUpToNine) {
  EXPECT_EQ(ParseNonNegativeInt("0"), 0);
  EXPECT_EQ(ParseNonNegativeInt("007"), 7);
  EXPECT_EQ(ParseNonNegativeInt("999999999"), 999999999);
  EXPECT_FALSE(ParseNonNegativeInt("1234567890"));
  EXPECT_FALSE(ParseNonNegativeInt("-1"));
  EXPECT_FALSE(ParseNonNegativeInt("+1"));
  EXPECT_FALSE(ParseNonNegativeInt("1.0"));
  EXPECT_FALSE(ParseNonNegativeInt(""));
}

}  // namespace
}  // namespace rio10
