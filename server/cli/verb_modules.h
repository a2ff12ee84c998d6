// Finding and loading the verb modules of `rio10` (server/cli/verb_module.h): the executable
// holds the dispatch table, the modules the code of the verbs, so a verb loads only the
// libraries its own module needs (docs/ARCHITECTURE.md, "What loads when").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "server/cli/verb_module.h"

namespace rio10::cli {

// Where a module is looked for, first match wins: <folder of the executable>/lib/rio10 (the
// build tree: build/rio10, build/lib/rio10/) and <folder>/../lib/rio10 (installed: bin/rio10,
// lib/rio10/).
std::vector<std::filesystem::path> VerbModuleDirs(const std::filesystem::path& executable);

// The file of a module: "render" -> "librio10_render_verbs.so".
std::string VerbModuleFileName(std::string_view module);

// Loads module `module` for `rio10 verb` from the folders of the running executable. The
// error names the file, the folders searched or the loader's reason, and what to do.
Expected<const VerbModule*> LoadVerbModule(std::string_view module, std::string_view verb);

// The function of verb `name` in a module's table, or nullptr.
VerbFunction FindModuleVerb(const VerbModule& module, std::string_view name);

}  // namespace rio10::cli
