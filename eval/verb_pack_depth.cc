// `rio10 pack-depth`: packs a split's depth maps into a depth store (eval/depth_store.h).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <string>

#include "eval/depth_store.h"
#include "eval/verbs.h"

namespace rio10 {

int RunPackDepth(int argc, char** argv) {
  CLI::App app{
      "Pack the rendered depth maps (ROOT/seqXX/seqXX_YY/frame-NNNNNN.rendered.depth.png) of a "
      "split into one store of zstd-compressed raw uint16 frames with checksums, which "
      "`rio10 eval --depth-store FILE` decodes several times faster than the PNGs.",
      "rio10 pack-depth"};
  std::string root, split_name = "val", out;
  PackDepthOptions options;
  options.quiet = false;
  app.add_option("--data", root, "dataset ROOT")->required();
  app.add_option("--split", split_name, "split: train, val or test")->capture_default_str();
  app.add_option("--out", out, "store file to write (replaced atomically)")->required();
  app.add_option("--level", options.zstd_level, "zstd compression level 1..19")
      ->capture_default_str()
      ->check(CLI::Range(1, 19));
  app.add_option("--jobs", options.threads, "threads (0 = all cores)")->capture_default_str();
  app.add_flag("--quiet", options.quiet, "no progress line and no summary");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const auto split = ParseSplit(split_name);
  if (!split) {
    std::fprintf(stderr, "rio10 pack-depth: unknown --split '%s'\n", split_name.c_str());
    return 2;
  }
  options.split = *split;
  auto dataset = Dataset::Open(root);
  if (!dataset) {
    std::fprintf(stderr, "rio10 pack-depth: %s\n", dataset.message().c_str());
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  auto stats = PackDepthStore(*dataset, options, out);
  if (!stats) {
    std::fprintf(stderr, "rio10 pack-depth: %s\n", stats.message().c_str());
    return 1;
  }
  if (!options.quiet) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("packed %zu frames of %s into %s: %.1f MB (%.1f%% of raw) in %.1f s\n",
                stats->frames, split_name.c_str(), out.c_str(), stats->stored_bytes / 1e6,
                stats->raw_bytes ? 100.0 * stats->stored_bytes / stats->raw_bytes : 0.0, seconds);
  }
  return 0;
}

}  // namespace rio10
