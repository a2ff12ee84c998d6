// The body of a verb module: its one exported function, listing the verbs of
// server/cli/verb_table.inc that the including file selects by defining
// RIO10_IN_<module>(name, function) as `{name, function},` first (the other modules' lines
// expand to nothing). Included by server/cli/*_verbs_module.cc and by rio10_main.cc (for the
// verbs of the executable itself).
#include <iterator>

#include "eval/cli/verbs.h"
#include "server/cli/verb_module.h"
#include "server/cli/verbs.h"
#include "submissions/verbs.h"

#ifndef RIO10_IN_executable
#define RIO10_IN_executable(name, function)
#endif
#ifndef RIO10_IN_core
#define RIO10_IN_core(name, function)
#endif
#ifndef RIO10_IN_render
#define RIO10_IN_render(name, function)
#endif
#ifndef RIO10_IN_baseline
#define RIO10_IN_baseline(name, function)
#endif
#ifndef RIO10_IN_server
#define RIO10_IN_server(name, function)
#endif
#define RIO10_VERB(module, name, function, summary) RIO10_IN_##module(name, function)

namespace {
constexpr rio10::cli::ModuleVerb kModuleVerbs[] = {
#include "server/cli/verb_table.inc"
};
constexpr rio10::cli::VerbModule kModule{rio10::cli::kVerbModuleAbi, kModuleVerbs,
                                         std::size(kModuleVerbs)};
}  // namespace

#undef RIO10_VERB

extern "C" __attribute__((visibility("default"))) const rio10::cli::VerbModule* rio10_verbs_v1() {
  return &kModule;
}
