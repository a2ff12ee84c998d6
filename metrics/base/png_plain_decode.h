// The fast path of metrics/base/image_decode.cc's PNG decoding: a plain, intact, non-interlaced
// PNG (the dataset's depth maps and instance images, the mesh textures) inflated by zlib in one
// call and unfiltered a whole row at a time, where libspng works a scanline and a byte at a time.
// It only ever says "decoded" or "not mine": every file it does not take as certainly intact and
// plain goes to libspng, which alone decides on refusals, so every check and error stays its.
#pragma once

#include <cstddef>
#include <string_view>

namespace rio10 {

// The PNG header fields the fast path needs (from libspng's already validated IHDR).
struct PlainPngHeader {
  std::size_t width = 0;
  std::size_t height = 0;
  int bit_depth = 0;
  int samples_per_pixel = 0;  // grey 1, grey + alpha 2, RGB 3, RGBA 4, palette 1
  bool interlaced = false;
};

// Decodes the image data of `png` (whole file bytes, whose header and chunks before the image
// data libspng has read without error) into `out` exactly as libspng's SPNG_FMT_PNG does: rows
// packed without filter bytes, 16-bit samples in host byte order; `size_bytes` must be that
// size. Returns false, with `out` in an unspecified state, unless all of these hold: not
// interlaced; every chunk's CRC right; the chunks after the first IDAT are IDATs and then
// one IEND, the last bytes of the file; a zlib stream with a 32 KiB window and no preset
// dictionary that ends, Adler-32 checked, exactly at the end of the last IDAT with exactly
// the image's bytes; every row filter 0-4.
bool DecodePlainPng(std::string_view png, const PlainPngHeader& header, void* out,
                    std::size_t size_bytes);

// The PNG Paeth predictor of left byte a, upper b, upper-left c (all 0-255) as the fast path
// computes it (for the exhaustive test against the PNG standard's formula).
int PaethPredictor(int a, int b, int c);

}  // namespace rio10
