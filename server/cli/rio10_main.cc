// `rio10 VERB [options]`: a dispatch table over the verbs (server/cli/verb_table.inc); each
// verb documents itself in `rio10 VERB --help`. The executable holds only this table and
// `version`: every other verb lives in a module loaded when it runs (verb_modules.h), so a
// verb pays start-up only for the libraries it uses.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "eval/cli_grammar/cli_grammar.h"
#include "server/cli/verb_modules.h"

namespace rio10 {
int RunVersion(int, char**) {
  std::printf("rio10 0.1.0\n");
  return 0;
}
}  // namespace rio10

// The executable's own verbs, as a module table (rio10_verbs_v1, defined by the include).
#define RIO10_IN_executable(name, function) {name, function},
#include "server/cli/verb_module_entry.inc"

namespace {

struct Verb {
  std::string_view name;
  std::string_view summary;
  std::string_view module;  // "executable" or the MODULE of librio10_MODULE_verbs.so
};

#define RIO10_VERB(module, name, function, summary) Verb{name, summary, #module},
constexpr Verb kVerbs[] = {
#include "server/cli/verb_table.inc"
};
#undef RIO10_VERB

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

// The verb's function: from the executable itself or from its module, loaded now.
rio10::cli::VerbFunction FindVerbFunction(const Verb& verb) {
  const rio10::cli::VerbModule* module = rio10_verbs_v1();
  if (verb.module != "executable") {
    auto loaded = rio10::cli::LoadVerbModule(verb.module, verb.name);
    if (!loaded) {
      std::fprintf(stderr, "rio10 %.*s: %s\n", static_cast<int>(verb.name.size()), verb.name.data(),
                   loaded.message().c_str());
      return nullptr;
    }
    module = *loaded;
  }
  const rio10::cli::VerbFunction run = rio10::cli::FindModuleVerb(*module, verb.name);
  if (run == nullptr) {
    std::fprintf(stderr, "rio10 %.*s: %s holds no such verb: rebuild rio10 and its modules\n",
                 static_cast<int>(verb.name.size()), verb.name.data(),
                 rio10::cli::VerbModuleFileName(verb.module).c_str());
  }
  return run;
}

// The last resort: an exception no verb handled ends the verb with a message and exit code 1,
// never std::terminate (exit 134).
int RunGuarded(const Verb& verb, int argc, char** argv) {
  const rio10::cli::VerbFunction run = FindVerbFunction(verb);
  if (run == nullptr) return 1;
  try {
    return run(argc, argv);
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
  if (std::strcmp(argv[1], "--version") == 0) return rio10::RunVersion(argc, argv);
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
