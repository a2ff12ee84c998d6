#include "metrics/base/embedded_text.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

TEST(EmbeddedText, ChunksAreJoinedInOrder) {
  const std::string_view chunks[] = {"ab", "", "c\xc3", "\xa9"};
  EXPECT_EQ(JoinEmbeddedChunks(chunks, 4), "abc\xc3\xa9");
  EXPECT_EQ(JoinEmbeddedChunks(chunks, 0), "");
  std::string out = "<";
  AppendEmbeddedChunks(chunks, 2, out);
  EXPECT_EQ(out, "<ab");
}

}  // namespace
}  // namespace rio10
