#include "server/cli/verb_modules.h"

#include <dlfcn.h>

#include <system_error>

namespace rio10::cli {
namespace fs = std::filesystem;

std::vector<fs::path> VerbModuleDirs(const fs::path& executable) {
  const fs::path dir = executable.parent_path();
  return {dir / "lib" / "rio10", (dir / ".." / "lib" / "rio10").lexically_normal()};
}

std::string VerbModuleFileName(std::string_view module) {
  return "librio10_" + std::string(module) + "_verbs.so";
}

Expected<const VerbModule*> LoadVerbModule(std::string_view module, std::string_view verb) {
  const std::string file_name = VerbModuleFileName(module);
  const std::string holds = "`rio10 " + std::string(verb) + "`";
  std::error_code ec;
  const fs::path executable = fs::canonical("/proc/self/exe", ec);
  if (ec) return Error{"cannot find the rio10 executable (/proc/self/exe): " + ec.message()};
  const std::vector<fs::path> dirs = VerbModuleDirs(executable);
  std::string searched;
  for (const fs::path& dir : dirs) {
    const fs::path path = dir / file_name;
    if (!fs::exists(path, ec)) {
      searched += (searched.empty() ? "" : ", ") + dir.string();
      continue;
    }
    // Every symbol bound now, so a broken install fails here with the loader's reason (as
    // fast as lazy binding: the cost is in the data relocations); never closed.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* reason = ::dlerror();
      return Error{"cannot load " + path.string() + ", which holds " + holds + ": " +
                   (reason != nullptr ? reason : "unknown loader error")};
    }
    const auto entry = reinterpret_cast<const VerbModule* (*)()>(::dlsym(handle, kVerbModuleEntry));
    const VerbModule* table = entry != nullptr ? entry() : nullptr;
    if (table == nullptr || table->abi_version != kVerbModuleAbi) {
      return Error{path.string() + " is not a verb module of this rio10 (no " +
                   std::string(kVerbModuleEntry) + " of ABI " + std::to_string(kVerbModuleAbi) +
                   "): rebuild rio10 and its modules together"};
    }
    return table;
  }
  return Error{"cannot find " + file_name + ", which holds " + holds + ", in " + searched +
               ": build the target rio10 (it builds every module) or install rio10 again"};
}

VerbFunction FindModuleVerb(const VerbModule& module, std::string_view name) {
  for (std::size_t i = 0; i < module.verb_count; ++i) {
    if (name == module.verbs[i].name) return module.verbs[i].run;
  }
  return nullptr;
}

}  // namespace rio10::cli
