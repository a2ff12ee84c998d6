// Adler-32 (RFC 1950), the checksum of a zlib stream's uncompressed bytes: AVX2 where the CPU
// has it (metrics/base/simd.h), else zlib's own adler32(). The same value either way
// (metrics/base/adler32_test.cc compares them).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rio10 {

// The Adler-32 of `size` bytes continuing from `adler` (1 for a fresh checksum).
std::uint32_t Adler32(std::uint32_t adler, const unsigned char* bytes, std::size_t size);

}  // namespace rio10
