#include "metrics/base/adler32.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <random>
#include <vector>

namespace rio10 {
namespace {

// Against zlib's adler32 (the reference): every size up to 3 chunks of the kernel and beyond,
// random bytes, all 0xFF (the largest sums), continued checksums, and a dataset-size buffer.
TEST(Adler32, EqualsZlibOnEverySizeAndFill) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<unsigned char> random(1 << 20), full(1 << 20, 0xFF);
  for (unsigned char& b : random) b = static_cast<unsigned char>(byte(rng));
  for (const auto* data : {&random, &full}) {
    for (std::size_t size = 0; size < 17000; size += size < 300 ? 1 : 97) {
      ASSERT_EQ(Adler32(1, data->data(), size), adler32_z(1, data->data(), size)) << size;
      ASSERT_EQ(Adler32(0xFFF0FFF0u, data->data() + 3, size),
                adler32_z(0xFFF0FFF0u, data->data() + 3, size))
          << size;
    }
    EXPECT_EQ(Adler32(1, data->data(), data->size()), adler32_z(1, data->data(), data->size()));
  }
}

}  // namespace
}  // namespace rio10
