// The fast path of metrics/base/image_decode.cc's PNG decoding, and the only PNG inflate and
// unfilter code of rio10 besides libspng: a plain, intact, non-interlaced PNG (the dataset's
// depth maps and instance images, the mesh textures) inflated by libdeflate in one call (its
// IDATs joined first when there are several) and unfiltered a row at a time with the serial
// part of each filter kept short, where libspng inflates through zlib a scanline at a time and
// unfilters a byte at a time (together about 2x the time of this path on a depth map).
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
// the image's bytes; every row filter 0-4. (libdeflate maps a few invalid deflate forms that
// no encoder writes and zlib refuses onto valid ones: such a stream under right CRCs and a
// right Adler-32 of what it decodes to is decoded here, where libspng would refuse it.)
bool DecodePlainPng(std::string_view png, const PlainPngHeader& header, void* out,
                    std::size_t size_bytes);

// Undoes row filter `filter` (0-4) in place on `row` of `bytes` bytes, `bpp` bytes a pixel
// (1, 2, 3, 4, 6 or 8; `bytes` whole pixels), `prior` the row above unfiltered (zeros above the
// first row), as the fast path does; false for another filter or `bpp` (for the tests).
bool UnfilterPngRow(int filter, unsigned char* row, const unsigned char* prior, std::size_t bytes,
                    std::size_t bpp);

// The PNG Paeth predictor of left byte a, upper b, upper-left c (all 0-255) as the fast path
// computes it (for the exhaustive test against the PNG standard's formula).
int PaethPredictor(int a, int b, int c);

}  // namespace rio10
