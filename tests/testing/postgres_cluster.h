// A PostgreSQL server for tests: Debian's binaries (/usr/lib/postgresql/N/bin, or
// RIO10_POSTGRES_BIN) run a cluster in a temporary data directory, listening only on a Unix
// socket inside it, as an unprivileged user (`nobody` through runuser when the tests run as
// root: initdb refuses root). One cluster per test executable, started on first use and
// stopped at exit; each test takes a fresh database of it. Tests of both backends are
// parametrised with DbBackend; without the binaries the PostgreSQL cases are skipped with the
// reason (GTEST_SKIP), never silently.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

namespace rio10::testing {

enum class DbBackend { kSqlite, kPostgres };

inline std::ostream& operator<<(std::ostream& out, DbBackend backend) {
  return out << (backend == DbBackend::kSqlite ? "Sqlite" : "Postgres");
}
// For INSTANTIATE_TEST_SUITE_P's names: "Sqlite", "Postgres".
struct DbBackendName {
  template <typename Info>
  std::string operator()(const Info& info) const {
    return info.param == DbBackend::kSqlite ? "Sqlite" : "Postgres";
  }
};

class PostgresCluster {
 public:
  // The cluster of this process, started on first call; nullptr with `why` set when the
  // binaries are absent or the cluster does not start.
  static PostgresCluster* Shared(std::string& why);
  ~PostgresCluster();
  PostgresCluster(const PostgresCluster&) = delete;
  PostgresCluster& operator=(const PostgresCluster&) = delete;

  // A new, empty database: its libpq URI (postgresql://rio10@/NAME?host=SOCKET_DIR).
  std::string NewDatabaseUri();
  // Stops the server at once (like a crash: -m immediate) and starts it again.
  bool Stop();
  bool Start();
  const std::filesystem::path& socket_dir() const { return root_; }

 private:
  PostgresCluster() = default;
  bool Run(const std::string& command, std::string* output = nullptr) const;
  std::filesystem::path bin_;
  std::filesystem::path root_;  // data/, the socket, the log
  int databases_ = 0;
  bool running_ = false;
};

// The database a test of `backend` uses: `sqlite_path`, or a new PostgreSQL database's URI;
// nullopt with `why` set when PostgreSQL is not available (the caller skips with it).
std::optional<std::string> TestDatabaseLocation(DbBackend backend,
                                                const std::filesystem::path& sqlite_path,
                                                std::string& why);

}  // namespace rio10::testing
