// What a verb module (build/lib/rio10/librio10_MODULE_verbs.so) gives `rio10`: its one
// exported function, `rio10_verbs_v1`, returns the table of the verbs it holds. Plain C types
// only, so the executable and a module share no C++ object across the boundary.
#pragma once

#include <cstddef>

namespace rio10::cli {

using VerbFunction = int (*)(int argc, char** argv);

struct ModuleVerb {
  const char* name;  // as typed after `rio10`
  VerbFunction run;
};

struct VerbModule {
  int abi_version;  // kVerbModuleAbi of the build that made the module
  const ModuleVerb* verbs;
  std::size_t verb_count;
};

// Raised when VerbModule or ModuleVerb change, so a stale module is refused with a message.
inline constexpr int kVerbModuleAbi = 1;
inline constexpr char kVerbModuleEntry[] = "rio10_verbs_v1";

}  // namespace rio10::cli

extern "C" const rio10::cli::VerbModule* rio10_verbs_v1();
