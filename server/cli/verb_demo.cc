// `rio10 demo`: the embedded default. Generates a small synthetic RIO10 world, runs the two
// baseline re-localizers, regenerates stats.txt, scores the baselines (reports with the
// challenge breakdown), scores scene retrieval and a "nothing moved" object baseline, then
// starts the leaderboard service with the baselines as entries (server/cli/demo_steps.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>

#include "eval/cli_grammar/cli_grammar.h"
#include "server/cli/demo_steps.h"
#include "server/cli/verbs.h"

namespace rio10 {
namespace {

void AddDemoOptions(CLI::App& app, DemoOptions& options) {
  app.add_option("--dir", options.dir,
                 "working folder for the world, predictions, reports, database")
      ->capture_default_str();
  app.add_option("--scenes", options.scenes, "synthetic rooms to generate")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--frames", options.frames, "frames per sequence")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--host", options.host, "leaderboard address")->capture_default_str();
  app.add_option("--port", options.port, "leaderboard port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--db", options.db,
                 "leaderboard database: an SQLite file or a PostgreSQL URI "
                 "postgresql://USER@HOST/DB (default: DIR/leaderboard.sqlite)");
  app.add_flag("--no-serve", options.no_serve, "stop after the offline reports (no leaderboard)");
  app.add_flag("--exit-after-submit", options.exit_after_submit,
               "start the leaderboard, submit the baselines, print the table, then stop it");
  cli::AddQuiet(app, options.quiet);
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
  if (const std::optional<int> exit_code = cli::Parse(app, argc, argv)) return *exit_code;
  if (Status done = RunDemoPipeline(options); !done) {
    std::fprintf(stderr, "rio10 demo: %s\n", done.message().c_str());
    return cli::kExitFailed;
  }
  return cli::kExitOk;
}

}  // namespace rio10
