// The wall clock in Unix seconds (the database's time unit).
#pragma once

#include <chrono>
#include <cstdint>

namespace rio10 {

inline std::int64_t NowSeconds() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace rio10
