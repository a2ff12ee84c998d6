// `rio10 synth`: writes a synthetic RIO10 world (eval/synth/synth_dataset.h, docs/SYNTHETIC.md).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "eval/synth/synth_dataset.h"

namespace rio10 {

int RunSynth(int argc, char** argv) {
  CLI::App app{
      "Generate a synthetic indoor world in the RIO10 layout (docs/FORMATS.md#dataset-layout): "
      "textured rooms "
      "with furniture, re-scans with moved/removed/added objects, a deformed blanket and "
      "lighting changes, hand-held camera paths; seqXX_01 trains, _02 validates, the rest test. "
      "Test poses go only to the hidden ground-truth folder.",
      "rio10 synth"};
  SynthOptions options;
  std::string root, hidden;
  app.add_option("--out", root,
                 "output folder ROOT (created; must be empty or an earlier synthetic world)")
      ->required();
  app.add_option(
      "--hidden-gt", hidden,
      "folder for the hidden ground truth (test_gt.txt, val_gt.txt); default ROOT.hidden "
      "next to ROOT");
  app.add_option("--scenes", options.scenes, "number of rooms (scenes seq01, seq02, ...)")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--rescans", options.rescans,
                 "re-scans per scene: one validation scan and RESCANS-1 test scans")
      ->check(CLI::Range(2, 98))
      ->capture_default_str();
  app.add_option("--frames", options.frames, "frames per sequence")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--seed", options.seed, "random seed; the same seed gives the same bytes")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--width", options.width_px,
                 "image width in pixels; intrinsics.txt stays for 540 px wide images and readers "
                 "scale by width/540")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_option("--height", options.height_px, "image height in pixels (default: width * 16 / 9)")
      ->check(CLI::Range(16, 4096));
  app.add_option("--jpeg-quality", options.jpeg_quality, "colour JPEG quality")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_flag("--force", options.overwrite, "replace an earlier synthetic world in ROOT");
  cli::AddQuiet(app, options.quiet);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  options.root = root;
  options.hidden_gt_dir = hidden;
  if (app.count("--height") == 0) options.height_px = (options.width_px * 16 + 4) / 9;
  if (Status s = options.Check(); !s) {
    std::fprintf(stderr, "rio10 synth: %s\n", s.message().c_str());
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  const auto summary = GenerateSynthDataset(options);
  if (!summary) {
    std::fprintf(stderr, "rio10 synth: %s\n", summary.message().c_str());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (options.quiet) return 0;
  std::printf("wrote %d sequences, %zu frames to %s in %.1f s\nhidden ground truth: %s\n",
              summary->sequences, summary->frames, options.root.string().c_str(), seconds,
              summary->hidden_gt_dir.string().c_str());
  return 0;
}

}  // namespace rio10
