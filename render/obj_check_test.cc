#include "render/obj_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace rio10 {
namespace {

using ::testing::HasSubstr;

std::string Check(const std::string& text) {
  const Status status = CheckObjText(text, "m.obj");
  return status.ok() ? "ok" : status.message();
}

const std::string kQuad =
    "# comment\nmtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 0.5 0.5 0.5\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0\nvn 0 0 1\nusemtl a\n";

TEST(CheckObjText, AcceptsEveryCornerFormAndRelativeIndices) {
  EXPECT_EQ(Check(kQuad + "f 1 2 3 4\n"), "ok");
  EXPECT_EQ(Check(kQuad + "f 1/1 2/2 3/3\n"), "ok");
  EXPECT_EQ(Check(kQuad + "f 1//1 2//1 3//1\n"), "ok");
  EXPECT_EQ(Check(kQuad + "f 1/1/1 2/2/1 3/3/1 # trailing comment\n"), "ok");
  EXPECT_EQ(Check(kQuad + "f -4/-4 -3/-3 -2/-2"), "ok");           // no final newline
  EXPECT_EQ(Check("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"), "ok");  // faces before vertices
  EXPECT_EQ(Check("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n"), "ok");
}

TEST(CheckObjText, TruncatedFilesNameTheLine) {
  EXPECT_EQ(Check(kQuad), "m.obj: 4 vertices but no faces (no 'f' lines): truncated file?");
  EXPECT_EQ(Check(kQuad + "f 1/1 2/2 3/3\nf 1/1 3/3"),
            "m.obj: line 14: a face needs at least 3 corners, found 2 (truncated file?): "
            "'f 1/1 3/3'");
  EXPECT_THAT(Check(kQuad + "f 1/1 2/2 3/"), HasSubstr("line 13: face corner '3/' ends in '/'"));
  EXPECT_THAT(Check(kQuad + "f 1/1 2/2 3\n"),
              HasSubstr("line 13: face corner '3' has another v/vt/vn form"));
  EXPECT_THAT(Check(kQuad + "f 1 2 3\nv 0.5 0.25"),
              HasSubstr("line 14: v needs 3 to 7 numbers, found 2 (truncated file?): "
                        "'v 0.5 0.25'"));
  EXPECT_THAT(Check(kQuad + "f 1 2 3\nvn 0 0"), HasSubstr("line 14: vn needs 3 numbers"));
  EXPECT_EQ(Check(""),
            "m.obj: no vertices (no 'v' lines in 0 lines): not an OBJ mesh or an "
            "empty file");
}

TEST(CheckObjText, IndicesOutOfRangeAndBadNumbers) {
  EXPECT_EQ(Check(kQuad + "f 1 2 3\nf 1 2 9\n"),
            "m.obj: line 14: vertex index 9 out of range (4 v lines): 'f 1 2 9'");
  EXPECT_EQ(Check(kQuad + "f 1/1 2/7 3/3\n"),
            "m.obj: line 13: texture coordinate index 7 out of range (4 vt lines): "
            "'f 1/1 2/7 3/3'");
  EXPECT_THAT(Check(kQuad + "f 1//2 2//1 3//1\n"),
              HasSubstr("line 13: normal index 2 out of range (1 vn lines)"));
  EXPECT_THAT(Check(kQuad + "f -5 1 2\n"),
              HasSubstr("line 13: relative vertex index -5 reaches before the first v line (4 so "
                        "far)"));
  EXPECT_THAT(Check(kQuad + "f 0 1 2\n"), HasSubstr("line 13: vertex index 0 (OBJ counts from 1)"));
  EXPECT_THAT(Check(kQuad + "f 1 2 x\n"),
              HasSubstr("line 13: vertex index 'x' of face corner 'x' is not an integer"));
  EXPECT_THAT(Check("v 0 0 zero\nf 1 1 1\n"),
              HasSubstr("m.obj: line 1: expected a number, found 'zero': 'v 0 0 zero'"));
  EXPECT_THAT(Check(kQuad + "f 1/1/1/1 2 3\n"), HasSubstr("has more than 3 indices"));
}

}  // namespace
}  // namespace rio10
