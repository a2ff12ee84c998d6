#include "metrics/base/file_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <thread>
#include <vector>

#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

std::size_t FileCount(const std::filesystem::path& folder) {
  std::size_t count = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder)) ++count;
  return count;
}

// Version v of a file: 64 KiB of one letter, so a torn write shows as mixed letters.
std::string Version(int v) { return std::string(1 << 16, static_cast<char>('a' + v % 26)); }

TEST(ReadFile, ReadsEveryByteAndNamesThePathAndTheOsError) {
  testing::TempDir dir;
  const std::string bytes = std::string("a\0b\r\n", 5) + std::string(200'000, 'z');
  ASSERT_TRUE(WriteFileAtomically(dir / "f.bin", bytes).ok());
  EXPECT_EQ(*ReadFile(dir / "f.bin"), bytes);
  ASSERT_TRUE(WriteFileAtomically(dir / "empty", "").ok());
  EXPECT_EQ(*ReadFile(dir / "empty"), "");
  const Expected<std::string> missing = ReadFile(dir / "missing.txt");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(), (dir / "missing.txt").string() +
                                   ": cannot open: " + std::generic_category().message(ENOENT));
  EXPECT_THAT(ReadFile(dir.path()).message(), HasSubstr(dir.path().string() + ": read error"));
}

TEST(WriteFileAtomically, CreatesFoldersReplacesAndLeavesNoTemporary) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir / "a/b/out.txt", "old").ok());
  ASSERT_TRUE(
      WriteFileAtomically(dir / "a/b/out.txt", "new", {.durable = true, .temp_folder = {}}).ok());
  EXPECT_EQ(*ReadFile(dir / "a/b/out.txt"), "new");
  EXPECT_EQ(FileCount(dir / "a/b"), 1u);
  const Status blocked = WriteFileAtomically(dir / "a/b/out.txt/inner", "x");
  EXPECT_FALSE(blocked.ok());
  EXPECT_THAT(blocked.message(), HasSubstr("out.txt"));
}

TEST(WriteFileAtomically, TheTemporaryCanLiveInAnotherFolder) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "tmp");
  const WriteOptions options{.durable = true, .temp_folder = dir / "tmp"};
  ASSERT_TRUE(WriteFileAtomically(dir / "objects/x", "bytes", options).ok());
  EXPECT_EQ(*ReadFile(dir / "objects/x"), "bytes");
  EXPECT_TRUE(std::filesystem::is_empty(dir / "tmp"));
}

TEST(WriteFileAtomically, ManyThreadsWritingOnePathEachPublishAWholeVersion) {
  testing::TempDir dir;
  const std::filesystem::path path = dir / "shared.txt";
  constexpr int kThreads = 16;
  constexpr int kWritesPerThread = 20;
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kWritesPerThread; ++i) {
        if (!WriteFileAtomically(path, Version(t * kWritesPerThread + i)).ok()) ++failures;
        const Expected<std::string> seen = ReadFile(path);
        if (seen.ok() && seen->find_first_not_of(seen->front()) != std::string::npos) ++failures;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(failures.load(), 0);
  const std::string last = *ReadFile(path);
  ASSERT_EQ(last.size(), std::size_t{1} << 16);
  EXPECT_EQ(last.find_first_not_of(last.front()), std::string::npos);
  EXPECT_EQ(FileCount(dir.path()), 1u);  // no temporary left behind
}

TEST(WriteFileAtomically, ProcessesWritingOnePathDoNotCollide) {
  testing::TempDir dir;
  const std::filesystem::path path = dir / "shared.txt";
  std::vector<pid_t> children;
  for (int p = 0; p < 4; ++p) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      bool ok = true;
      for (int i = 0; i < 20; ++i) ok = WriteFileAtomically(path, Version(p + i)).ok() && ok;
      ::_exit(ok ? 0 : 1);
    }
    children.push_back(pid);
  }
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  EXPECT_EQ(ReadFile(path)->size(), std::size_t{1} << 16);
  EXPECT_EQ(FileCount(dir.path()), 1u);
}

TEST(CreateTempFile, NamesAreUniqueAndExclusive) {
  testing::TempDir dir;
  Expected<TempFile> a = CreateTempFile(dir.path(), "out.txt");
  Expected<TempFile> b = CreateTempFile(dir.path(), "out.txt");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->path, b->path);
  EXPECT_THAT(a->path.filename().string(), ::testing::StartsWith("out.txt.tmp."));
  ::close(a->fd);
  ::close(b->fd);
  ASSERT_TRUE(RenameIntoPlace(a->path, dir / "out.txt", true).ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "out.txt"));
  EXPECT_FALSE(RenameIntoPlace(dir / "gone", dir / "x", false).ok());
}

}  // namespace
}  // namespace rio10
