// What loads when (docs/ARCHITECTURE.md): `rio10 version` maps no verb module and none of the
// heavy libraries; the verbs over pose files and tables map only the core module, without the
// renderer, OpenCV's features, Qhull or the server stack; a rendering verb maps its module
// (the control that proves the loader log is read); a missing module is named with where it
// was looked for; each module exports one symbol. The libraries come from the dynamic
// loader's own log (LD_DEBUG=files), which lists dlopen'ed objects too.
#include "server/cli/verb_modules.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/fixture_files.h"
#include "tests/testing/process_test_util.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/test_world.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

struct LoggedRun {
  int exit_code = -1;
  std::string errors;
  std::set<std::string> libraries;               // file names of every shared object loaded
  std::map<std::string, std::string> loaded_by;  // library -> the object that needed it
};

// `binary ARGS...` with the loader's log in DIR/ld.PID; stdout discarded.
LoggedRun RunLogged(const fs::path& binary, const std::vector<std::string>& args,
                    const fs::path& dir) {
  const fs::path log_prefix = dir / "ld";
  const fs::path errors = dir / "stderr.txt";
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen("/dev/null", "w", stdout) == nullptr ||
        std::freopen(errors.c_str(), "w", stderr) == nullptr) {
      _exit(127);
    }
    setenv("LD_DEBUG", "files", 1);
    setenv("LD_DEBUG_OUTPUT", log_prefix.c_str(), 1);
    std::vector<std::string> argv_strings = {binary.string()};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : argv_strings) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  LoggedRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.errors = testing::ReadWholeFile(errors);
  const fs::path log = log_prefix.string() + "." + std::to_string(pid);
  std::istringstream lines(testing::ReadWholeFile(log));
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t at = line.find("file=");
    if (at == std::string::npos) continue;
    if (line.find("needed by") == std::string::npos &&
        line.find("dynamically loaded by") == std::string::npos) {
      continue;
    }
    // "file=libfoo.so.1 [0];  needed by /path/libbar.so.2 [0]" (or "dynamically loaded by")
    const std::string path = line.substr(at + 5, line.find_first_of(" \t", at) - at - 5);
    const std::string library = fs::path(path).filename().string();
    const std::size_t by = line.find(" by ");
    const std::string requester = line.substr(by + 4, line.find(' ', by + 4) - by - 4);
    run.libraries.insert(library);
    run.loaded_by.emplace(library, fs::path(requester).filename().string());
  }
  fs::remove(log);
  return run;
}

// Whether `library` came in through an object named `root...`: itself, or needed by it
// (transitively).
bool BroughtInBy(const LoggedRun& run, std::string library, const std::string& root) {
  for (int depth = 0; depth < 64; ++depth) {
    if (library.rfind(root, 0) == 0) return true;
    const auto requester = run.loaded_by.find(library);
    if (requester == run.loaded_by.end()) return false;
    library = requester->second;
  }
  return false;
}

// The loaded libraries whose name starts with one of `prefixes`, except those brought in by
// one of `exempt_roots`.
std::vector<std::string> Matching(const LoggedRun& run, const std::vector<std::string>& prefixes,
                                  const std::vector<std::string>& exempt_roots = {}) {
  std::vector<std::string> found;
  for (const std::string& library : run.libraries) {
    if (std::any_of(exempt_roots.begin(), exempt_roots.end(),
                    [&](const std::string& root) { return BroughtInBy(run, library, root); })) {
      continue;
    }
    for (const std::string& prefix : prefixes) {
      if (library.rfind(prefix, 0) == 0) found.push_back(library);
    }
  }
  return found;
}

// Never in the start-up path of the light verbs: the renderer, mesh and texture readers,
// OpenCV, Qhull, the server stack.
const std::vector<std::string> kHeavy = {"libembree",         "libOpenImageIO", "libtinyobjloader",
                                         "libqhull",          "libopencv",      "libsqlite3",
                                         "libsodium",         "libcpp-httplib", "librio10_render",
                                         "librio10_baseline", "librio10_server"};

// While the dataset's image reading still goes through OpenCV (opencv_imgcodecs in
// eval/dataset/CMakeLists.txt), the core verbs map OpenCV core, imgcodecs and everything they
// need (GDAL brings Qhull and SQLite); once it does not, none of it may load. Set by
// server/cli/CMakeLists.txt from those links.
std::vector<std::string> ExemptForCoreVerbs() {
  const char* links_opencv = std::getenv("RIO10_DATASET_LINKS_OPENCV");
  if (links_opencv == nullptr || std::string(links_opencv) != "1") return {};
  return {"libopencv_imgcodecs", "libopencv_core"};
}

class VerbModulesTest : public ::testing::Test {
 protected:
  LoggedRun Rio10(const std::vector<std::string>& args) {
    return RunLogged(testing::Rio10Binary(), args, dir_.path());
  }
  testing::TempDir dir_;
};

TEST_F(VerbModulesTest, VersionMapsNoModuleAndNoHeavyLibrary) {
  const LoggedRun run = Rio10({"version"});
  ASSERT_EQ(run.exit_code, 0) << run.errors;
  ASSERT_FALSE(run.libraries.empty()) << "no loader log was read";
  EXPECT_THAT(Matching(run, kHeavy), IsEmpty());
  EXPECT_THAT(Matching(run, {"librio10_", "libtbb", "libz.", "libzstd"}), IsEmpty());
}

TEST_F(VerbModulesTest, ValidateAndEvalMapOnlyTheCoreModule) {
  const testing::TestWorld world = testing::WriteTestWorld(dir_ / "world");
  const fs::path pred = dir_ / "pred.txt";
  testing::WriteTextFile(pred, testing::ValPrediction(world, 0.01));

  const LoggedRun validate =
      Rio10({"validate", "--data", world.data.string(), "--quiet", pred.string()});
  ASSERT_EQ(validate.exit_code, 0) << validate.errors;
  EXPECT_TRUE(validate.libraries.count("librio10_core_verbs.so"));
  EXPECT_THAT(Matching(validate, kHeavy, ExemptForCoreVerbs()), IsEmpty());

  const LoggedRun eval = Rio10({"eval", "--data", world.data.string(), "--out",
                                (dir_ / "out").string(), "--quiet", pred.string()});
  ASSERT_EQ(eval.exit_code, 0) << eval.errors;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
  EXPECT_THAT(Matching(eval, kHeavy, ExemptForCoreVerbs()), IsEmpty());
}

TEST_F(VerbModulesTest, ARenderingVerbMapsItsModuleAndTheRenderer) {
  const LoggedRun run = Rio10({"render", "--help"});
  ASSERT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_TRUE(run.libraries.count("librio10_render_verbs.so"));
  EXPECT_THAT(Matching(run, {"libembree"}), ::testing::SizeIs(1));
  EXPECT_THAT(Matching(run, {"librio10_core", "librio10_server"}), IsEmpty());
}

TEST_F(VerbModulesTest, AMissingModuleIsNamedWithTheFoldersSearched) {
  const fs::path lone = dir_ / "bin" / "rio10";
  fs::create_directories(lone.parent_path());
  fs::copy_file(testing::Rio10Binary(), lone);
  const LoggedRun render = RunLogged(lone, {"render", "--help"}, dir_.path());
  EXPECT_EQ(render.exit_code, 1);
  EXPECT_THAT(render.errors, HasSubstr("librio10_render_verbs.so"));
  EXPECT_THAT(render.errors, HasSubstr((dir_ / "bin" / "lib" / "rio10").string()));
  EXPECT_THAT(render.errors, HasSubstr((dir_ / "lib" / "rio10").string()));
  EXPECT_EQ(RunLogged(lone, {"version"}, dir_.path()).exit_code, 0);
}

TEST_F(VerbModulesTest, TheInstalledLayoutFindsModulesBesideBin) {
  fs::create_directories(dir_ / "bin");
  fs::copy_file(testing::Rio10Binary(), dir_ / "bin" / "rio10");
  fs::create_directories(dir_ / "lib");
  fs::create_directory_symlink(testing::Rio10Binary().parent_path() / "lib" / "rio10",
                               dir_ / "lib" / "rio10");
  const LoggedRun run = RunLogged(dir_ / "bin" / "rio10", {"filters", "--help"}, dir_.path());
  EXPECT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_TRUE(run.libraries.count("librio10_core_verbs.so"));
}

TEST(VerbModuleTableTest, TheCoreModuleHoldsItsVerbsOnly) {
  // This test runs from <build>/tests, so the modules are found as ../lib/rio10.
  const auto core = cli::LoadVerbModule("core", "eval");
  ASSERT_TRUE(core.ok()) << core.message();
  EXPECT_NE(cli::FindModuleVerb(**core, "eval"), nullptr);
  EXPECT_NE(cli::FindModuleVerb(**core, "validate"), nullptr);
  EXPECT_EQ(cli::FindModuleVerb(**core, "render"), nullptr);
  EXPECT_EQ(cli::FindModuleVerb(**core, "version"), nullptr);
}

TEST(VerbModuleTableTest, EachModuleExportsOnlyItsEntry) {
  for (const char* module : {"core", "render", "baseline", "server"}) {
    const fs::path path =
        testing::Rio10Binary().parent_path() / "lib" / "rio10" / cli::VerbModuleFileName(module);
    ASSERT_TRUE(fs::exists(path)) << path;
    const std::string command = "nm -D --defined-only " + testing::ShellQuote(path.string());
    std::FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string symbols;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) symbols += buffer;
    ASSERT_EQ(::pclose(pipe), 0) << command;
    std::vector<std::string> names;
    std::istringstream lines(symbols);
    std::string address, kind, name;
    while (lines >> address >> kind >> name) names.push_back(name);
    EXPECT_THAT(names, ::testing::ElementsAre("rio10_verbs_v1")) << path;
  }
}

}  // namespace
}  // namespace rio10
