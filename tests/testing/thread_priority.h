// How the kernel sees a thread's priority, for tests of the scoring threads: the CPUs this
// thread may run on (sched_getaffinity) and the nice value and scheduling policy that
// /proc/PID/task/TID/stat reports (fields 19 and 41).
#pragma once

#include <sched.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace rio10::testing {

// The CPUs the calling thread may run on.
inline std::set<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::set<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.insert(cpu);
  }
  return cpus;
}

struct StatPriority {
  int nice = 0;
  int policy = -1;
};

// The nice value and policy of a /proc/.../stat file; nullopt when it is gone or cut short
// (the thread ended).
inline std::optional<StatPriority> ReadStatPriority(const std::filesystem::path& stat_path) {
  std::ifstream in(stat_path);
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t paren = stat.rfind(')');  // the name in parentheses may hold spaces
  if (paren == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(paren + 2));  // from field 3 (state) on
  const std::vector<std::string> field((std::istream_iterator<std::string>(fields)),
                                       std::istream_iterator<std::string>());
  if (field.size() <= 41 - 3) return std::nullopt;
  return StatPriority{std::stoi(field[19 - 3]), std::stoi(field[41 - 3])};
}

}  // namespace rio10::testing
