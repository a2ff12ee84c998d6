#include "tests/testing/postgres_cluster.h"

#include <libpq-fe.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

namespace rio10::testing {
namespace {

std::string Quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The newest /usr/lib/postgresql/N/bin holding initdb, pg_ctl and postgres.
std::optional<std::filesystem::path> FindBinaries() {
  if (const char* bin = std::getenv("RIO10_POSTGRES_BIN"); bin && *bin) {
    return std::filesystem::path(bin);
  }
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/usr/lib/postgresql", ec)) {
    const std::filesystem::path bin = entry.path() / "bin";
    if (std::filesystem::exists(bin / "initdb") && std::filesystem::exists(bin / "pg_ctl") &&
        std::filesystem::exists(bin / "postgres")) {
      found.push_back(bin);
    }
  }
  if (found.empty()) return std::nullopt;
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return std::atoi(a.parent_path().filename().c_str()) <
           std::atoi(b.parent_path().filename().c_str());
  });
  return found.back();
}

// Commands run as `nobody` when this process is root (PostgreSQL refuses to run as root).
std::string AsServerUser() { return geteuid() == 0 ? "runuser -u nobody -- " : ""; }

std::unique_ptr<PostgresCluster>& Instance() {
  static std::unique_ptr<PostgresCluster> cluster;
  return cluster;
}

}  // namespace

bool PostgresCluster::Run(const std::string& command, std::string* output) const {
  const std::filesystem::path log = root_ / "command.log";
  const std::string full = command + " >" + Quote(log.string()) + " 2>&1 </dev/null";
  const int status = std::system(full.c_str());
  if (output != nullptr) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    *output = text.str();
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

PostgresCluster* PostgresCluster::Shared(std::string& why) {
  std::unique_ptr<PostgresCluster>& cluster = Instance();
  if (cluster) return cluster.get();
  static std::string failure;
  if (!failure.empty()) {
    why = failure;
    return nullptr;
  }
  const std::optional<std::filesystem::path> bin = FindBinaries();
  if (!bin) {
    failure =
        "PostgreSQL server binaries not found (no /usr/lib/postgresql/N/bin/initdb; install "
        "Debian's postgresql package or set RIO10_POSTGRES_BIN): the PostgreSQL cases are "
        "skipped";
    why = failure;
    return nullptr;
  }
  std::unique_ptr<PostgresCluster> made(new PostgresCluster());
  made->bin_ = *bin;
  char pattern[] = "/tmp/rio10-pg-XXXXXX";
  if (mkdtemp(pattern) == nullptr) {
    failure = "cannot create a temporary folder for the PostgreSQL cluster";
    why = failure;
    return nullptr;
  }
  made->root_ = pattern;
  if (geteuid() == 0) {
    const passwd* nobody = getpwnam("nobody");
    if (nobody == nullptr || chown(pattern, nobody->pw_uid, nobody->pw_gid) != 0) {
      failure = "cannot hand " + made->root_.string() + " to the user nobody";
      why = failure;
      return nullptr;
    }
  }
  std::string output;
  const std::string initdb = AsServerUser() + Quote((made->bin_ / "initdb").string()) + " -D " +
                             Quote((made->root_ / "data").string()) +
                             " -U rio10 -A trust -E UTF8 --locale=C --no-sync";
  // The command log is written by root's shell redirection, into the folder nobody owns.
  if (!made->Run(initdb, &output)) {
    failure = "initdb failed: " + output;
    why = failure;
    return nullptr;
  }
  if (!made->Start()) {
    std::ifstream in(made->root_ / "server.log");
    std::stringstream text;
    text << in.rdbuf();
    failure = "the PostgreSQL test server did not start: " + text.str();
    why = failure;
    return nullptr;
  }
  cluster = std::move(made);
  return cluster.get();
}

bool PostgresCluster::Start() {
  // Unix socket only (no TCP port to collide with). fsync off (the machine does not crash in a
  // test), but commits stay synchronous: Stop() kills the server, and a committed row must
  // survive that as in production.
  const std::string options = "-k " + root_.string() +
                              " -c listen_addresses= -c fsync=off -c full_page_writes=off "
                              "-c max_connections=200";
  const std::string command = AsServerUser() + Quote((bin_ / "pg_ctl").string()) + " -D " +
                              Quote((root_ / "data").string()) + " -l " +
                              Quote((root_ / "server.log").string()) + " -w -t 60 -o " +
                              Quote(options) + " start";
  running_ = Run(command);
  return running_;
}

bool PostgresCluster::Stop() {
  const std::string command = AsServerUser() + Quote((bin_ / "pg_ctl").string()) + " -D " +
                              Quote((root_ / "data").string()) + " -m immediate -w stop";
  const bool stopped = Run(command);
  if (stopped) running_ = false;
  return stopped;
}

PostgresCluster::~PostgresCluster() {
  if (running_) Stop();
  std::error_code ec;
  std::filesystem::remove_all(root_, ec);
}

std::string PostgresCluster::NewDatabaseUri() {
  const std::string host = "host=" + root_.string();
  const std::string admin_uri = "postgresql://rio10@/postgres?" + host;
  const std::string name =
      "rio10_test_" + std::to_string(getpid()) + "_" + std::to_string(++databases_);
  PGconn* conn = PQconnectdb(admin_uri.c_str());
  if (PQstatus(conn) == CONNECTION_OK) {
    PGresult* result = PQexec(conn, ("CREATE DATABASE " + name).c_str());
    PQclear(result);
  }
  PQfinish(conn);
  return "postgresql://rio10@/" + name + "?" + host;
}

std::optional<std::string> TestDatabaseLocation(DbBackend backend,
                                                const std::filesystem::path& sqlite_path,
                                                std::string& why) {
  if (backend == DbBackend::kSqlite) return sqlite_path.string();
  PostgresCluster* cluster = PostgresCluster::Shared(why);
  if (cluster == nullptr) return std::nullopt;
  return cluster->NewDatabaseUri();
}

}  // namespace rio10::testing
