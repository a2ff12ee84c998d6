// `rio10 VERB [options]`: a dispatch table over the verbs; each verb documents itself in
// `rio10 VERB --help`.
#include <array>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "eval/cli/verbs.h"
#include "eval/cli_grammar/cli_grammar.h"
#include "server/cli/verbs.h"
#include "submissions/verbs.h"

namespace {

struct Verb {
  std::string_view name;
  std::string_view summary;
  int (*run)(int argc, char** argv);
};

int RunVersion(int, char**) {
  std::printf("rio10 0.1.0\n");
  return 0;
}

constexpr auto kVerbs = std::to_array<Verb>({
    {"version", "print the toolkit version", RunVersion},
    {"validate", "check a pose file against a split: problems by line, coverage",
     rio10::RunValidate},
    {"synth", "generate a synthetic RIO10 world (rooms, re-scans, renders, annotations)",
     rio10::RunSynth},
    {"baseline", "baseline re-localizers (image retrieval, ORB + PnP) writing a pose file",
     rio10::RunBaseline},
    {"render", "render depth, colour, instance ids and visibility of a mesh for poses",
     rio10::RunRender},
    {"retrieval", "scene retrieval top-1/3/5 of 3DSSG scene graphs (3D-3D or 2D-3D)",
     rio10::RunRetrieval},
    {"objects", "object instance re-localization recall, symmetry- and look-alike-aware",
     rio10::RunObjects},
    {"stats", "regenerate stats.txt: scene change, frame difficulty, pose novelty",
     rio10::RunStats},
    {"eval", "score camera re-localization predictions: DCRE, recall, filters, report",
     rio10::RunEval},
    {"compare", "several methods on one split: overlaid report, LaTeX/CSV/Markdown tables",
     rio10::RunCompare},
    {"filters", "challenge filters of stats.txt: frame counts, per-filter e_f(0.15)",
     rio10::RunFilters},
    {"pack-depth", "pack a split's depth maps into a checksummed lz4/zstd store for eval",
     rio10::RunPackDepth},
    {"serve", "run the leaderboard web service (API, pages, scoring workers)", rio10::RunServe},
    {"worker", "score queued leaderboard submissions beside `rio10 serve`", rio10::RunWorker},
    {"admin", "leaderboard accounts: add-user, reset-token, disable, set-password, list",
     rio10::RunAdmin},
    {"submit", "upload a pose file to a leaderboard and wait for the score", rio10::RunSubmit},
    {"demo", "synthetic world, baselines, stats, reports and a local leaderboard in one go",
     rio10::RunDemo},
});

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "rio10: evaluation toolkit for the RIO10 indoor camera re-localization benchmark\n\n"
               "Usage: rio10 VERB [options]    (rio10 VERB --help for the options of a verb)\n\n"
               "Every verb: --help, --quiet (errors only); exit code 0 done, 1 an input is "
               "unusable or\nthe work failed, 2 a bad command line (docs/CLI.md).\n\n"
               "Verbs:\n");
  for (const Verb& verb : kVerbs) {
    std::fprintf(out, "  %-12.*s %.*s\n", static_cast<int>(verb.name.size()), verb.name.data(),
                 static_cast<int>(verb.summary.size()), verb.summary.data());
  }
}

// The last resort: an exception no verb handled ends the verb with a message and exit code 1,
// never std::terminate (exit 134).
int RunGuarded(const Verb& verb, int argc, char** argv) {
  try {
    return verb.run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rio10 %.*s: internal error: %s\n", static_cast<int>(verb.name.size()),
                 verb.name.data(), e.what());
  } catch (...) {
    std::fprintf(stderr, "rio10 %.*s: internal error (unknown exception)\n",
                 static_cast<int>(verb.name.size()), verb.name.data());
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) return RunVersion(argc, argv);
  for (const Verb& verb : kVerbs) {
    if (verb.name == argv[1]) return RunGuarded(verb, argc - 1, argv + 1);
  }
  std::vector<std::string_view> names;
  for (const Verb& verb : kVerbs) names.push_back(verb.name);
  const std::string closest = rio10::cli::ClosestName(argv[1], names);
  if (!closest.empty()) {
    std::fprintf(stderr, "rio10: unknown verb '%s'; did you mean '%s'?\n\n", argv[1],
                 closest.c_str());
  } else {
    std::fprintf(stderr, "rio10: unknown verb '%s'\n\n", argv[1]);
  }
  PrintUsage(stderr);
  return rio10::cli::kExitUsage;
}
