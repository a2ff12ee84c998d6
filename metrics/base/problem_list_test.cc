#include "metrics/base/problem_list.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rio10 {
namespace {

TEST(SanitizedUtf8, CutsAtACharacterBoundaryNeverInsideOne) {
  const std::string text = std::string(4, 'a') + "\xC3\xA9" + "\xE2\x82\xAC" + "z";  // é €
  EXPECT_EQ(SanitizedUtf8(text, 4), "aaaa...");
  EXPECT_EQ(SanitizedUtf8(text, 5), "aaaa\xC3\xA9...");
  EXPECT_EQ(SanitizedUtf8(text, 6), "aaaa\xC3\xA9\xE2\x82\xAC...");
  EXPECT_EQ(SanitizedUtf8(text, 7), text);
  EXPECT_EQ(SanitizedUtf8(text, 100), text);
}

TEST(SanitizedUtf8, InvalidBytesAndControlCharactersBecomeQuestionMarks) {
  EXPECT_EQ(SanitizedUtf8("a\xFF"
                          "b",
                          10),
            "a?b");
  EXPECT_EQ(SanitizedUtf8("a\x01\tb\x7F", 10), "a?\tb?");
  EXPECT_EQ(SanitizedUtf8("\xC3", 10), "?");       // a lead byte at the end
  EXPECT_EQ(SanitizedUtf8("\xC0\xAF", 10), "??");  // overlong
  EXPECT_EQ(SanitizedUtf8("\xE2\x82", 10), "??");  // cut sequence
}

TEST(Quoted, WrapsTheTextInTheQuoteCharacter) {
  EXPECT_EQ(Quoted("a b"), "\"a b\"");
  EXPECT_EQ(Quoted("", '\''), "''");
  EXPECT_EQ(Quoted(std::string_view("x\0y", 3), '\''), std::string("'x\0y'", 5));
}

struct Problem {
  int line = 0;
  bool error = true;
};

TEST(CappedProblems, KeepsTheFirstAndCountsTheRestWithTheirErrors) {
  std::vector<Problem> kept;
  std::size_t dropped = 0, errors_dropped = 0;
  CappedProblems<Problem> problems(kept, dropped, errors_dropped, 2);
  problems.Add({1, true}, true);
  EXPECT_TRUE(problems.Admit(false));
  problems.Add({2, false}, false);
  EXPECT_FALSE(problems.Admit(true));  // counted, not kept
  problems.Add({4, false}, false);
  EXPECT_EQ(kept.size(), 2u);
  EXPECT_EQ(dropped, 2u);
  EXPECT_EQ(errors_dropped, 1u);
}

TEST(CappedProblems, InsertByLineKeepsLineOrderAndDropsTheLast) {
  std::vector<Problem> kept;
  std::size_t dropped = 0, errors_dropped = 0;
  CappedProblems<Problem> problems(kept, dropped, errors_dropped, 3);
  problems.Add({2, true}, true);
  problems.Add({5, true}, true);
  problems.InsertByLine({0, false}, [](const Problem& p) { return p.error; });
  problems.InsertByLine({3, false}, [](const Problem& p) { return p.error; });
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0].line, 0);
  EXPECT_EQ(kept[1].line, 2);
  EXPECT_EQ(kept[2].line, 3);
  EXPECT_EQ(dropped, 1u);         // line 5 fell off the end
  EXPECT_EQ(errors_dropped, 1u);  // and it was an error
}

}  // namespace
}  // namespace rio10
