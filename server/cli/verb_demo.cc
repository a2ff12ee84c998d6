// `rio10 demo`: the embedded default. Generates a small synthetic RIO10 world, runs the two
// baseline re-localizers, regenerates stats.txt, scores the baselines (reports with the
// challenge breakdown), scores scene retrieval and a "nothing moved" object baseline, then
// starts the leaderboard service with the baselines as entries (server/cli/demo_steps.h).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "server/cli/demo_steps.h"
#include "server/cli/verbs.h"

namespace rio10 {
namespace {

void AddDemoOptions(CLI::App& app, DemoOptions& options) {
  app.add_option("--dir", options.dir,
                 "working folder for the world, predictions, reports, database")
      ->capture_default_str();
  app.add_option("--scenes", options.scenes, "synthetic rooms to generate")->capture_default_str();
  app.add_option("--frames", options.frames, "frames per sequence")->capture_default_str();
  app.add_option("--host", options.host, "leaderboard address")->capture_default_str();
  app.add_option("--port", options.port, "leaderboard port")->capture_default_str();
  app.add_flag("--no-serve", options.no_serve, "stop after the offline reports (no leaderboard)");
  app.add_flag("--exit-after-submit", options.exit_after_submit,
               "start the leaderboard, submit the baselines, print the table, then stop it");
  app.add_flag("--quiet", options.quiet, "no progress lines in the steps");
}

}  // namespace

int RunDemo(int argc, char** argv) {
  CLI::App app{
      "The embedded default: generate a synthetic RIO10 world, run the baseline re-localizers, "
      "regenerate stats.txt, score the baselines, scene retrieval and object re-localization, and "
      "serve the camera baselines on a local leaderboard. "
      "A rerun reuses what exists (delete DIR to start over).",
      "rio10 demo"};
  DemoOptions options;
  AddDemoOptions(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (Status done = RunDemoPipeline(options); !done) {
    std::fprintf(stderr, "rio10 demo: %s\n", done.message().c_str());
    return 1;
  }
  return 0;
}

}  // namespace rio10
