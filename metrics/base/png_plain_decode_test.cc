#include "metrics/base/png_plain_decode.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace rio10 {
namespace {

// The PNG specification's Paeth predictor (section 9.4), the reference.
int SpecPaeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  if (pb <= pc) return b;
  return c;
}

TEST(PngPlainDecode, PaethPredictorEqualsTheSpecOnEveryByteTriple) {
  int differing = 0;
  for (int a = 0; a < 256; ++a)
    for (int b = 0; b < 256; ++b)
      for (int c = 0; c < 256; ++c)
        if (PaethPredictor(a, b, c) != SpecPaeth(a, b, c) && ++differing <= 5) {
          ADD_FAILURE() << "a " << a << " b " << b << " c " << c << ": " << PaethPredictor(a, b, c)
                        << " vs " << SpecPaeth(a, b, c);
        }
  EXPECT_EQ(differing, 0);
}

}  // namespace
}  // namespace rio10
