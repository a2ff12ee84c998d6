// `rio10 pack-depth`: packs a split's depth maps into a depth store (eval/dataset/depth_store.h).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/dataset/depth_store.h"

namespace rio10 {

int RunPackDepth(int argc, char** argv) {
  CLI::App app{
      "Pack the rendered depth maps (ROOT/seqXX/seqXX_YY/frame-NNNNNN.rendered.depth.png) of a "
      "split into one store (format version 2, docs/FORMATS.md): per frame the uint16 pixels as "
      "two byte planes, row-delta coded when that saves >= 1/16, compressed with LZ4HC (default) "
      "or zstd, with an XXH3-64 pixel checksum verified on every read. `rio10 eval --depth-store "
      "FILE` reads a 540x960 frame in ~0.25 ms (~0.45 ms with zstd; ~2.5 ms from the PNG). "
      "Stores of format version 1 (zstd over raw uint16) must be re-packed.",
      "rio10 pack-depth"};
  std::string root, split_name, out, codec_name = "lz4";
  PackDepthOptions options;
  app.add_option("--data", root, "dataset ROOT")->required();
  cli::AddSplit(app, split_name, {"train", "val", "test"}, "the split whose depth maps are packed");
  app.add_option("--out", out, "store file to write (replaced atomically)")->required();
  app.add_option("--codec", codec_name,
                 "lz4 (fastest to decode) or zstd (~10% fewer bytes than the default on "
                 "rendered depth, reads ~1.8x slower)")
      ->capture_default_str()
      ->check(CLI::IsMember({"lz4", "zstd"}));
  app.add_option("--level", options.codec.level,
                 "lz4: 0 = fast (packs ~2x faster, ~2x the bytes on rendered depth, reads "
                 "~1.3x slower), 3..12 = LZ4HC (default 4); zstd: 1..19 (default 1)")
      ->check(CLI::Range(0, 19));
  cli::AddJobs(app, options.threads);
  cli::AddQuiet(app, options.quiet);
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  options.split = *ParseSplit(split_name);
  options.codec.codec = *ParseDepthCodec(codec_name);
  if (auto why = CheckDepthCodecLevel(options.codec)) {
    std::fprintf(stderr, "rio10 pack-depth: --level: %s\n", why->c_str());
    return cli::kExitUsage;
  }
  auto dataset = Dataset::Open(root);
  if (!dataset) {
    std::fprintf(stderr, "rio10 pack-depth: %s\n", dataset.message().c_str());
    return cli::DatasetOpenExitCode(root);
  }
  const auto start = std::chrono::steady_clock::now();
  auto stats = PackDepthStore(*dataset, options, out);
  if (!stats) {
    std::fprintf(stderr, "rio10 pack-depth: %s\n", stats.message().c_str());
    return cli::kExitFailed;
  }
  if (!options.quiet) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("packed %zu frames of %s into %s (%s): %.1f MB (%.1f%% of raw) in %.1f s\n",
                stats->frames, split_name.c_str(), out.c_str(), codec_name.c_str(),
                stats->stored_bytes / 1e6,
                stats->raw_bytes ? 100.0 * stats->stored_bytes / stats->raw_bytes : 0.0, seconds);
  }
  return 0;
}

}  // namespace rio10
