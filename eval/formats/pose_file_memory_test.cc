// What the pose-file parser allocates for a hostile file: every allocation of this test
// program goes through the operator new below, which records the largest single request.
// Replays the finding "a 255 KB gzip of newlines reserves about 28 GB": the parser reserved
// one record per newline before reading a line.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "eval/formats/pose_file.h"
#include "metrics/base/gzip.h"

namespace {

std::atomic<std::size_t> largest_request_bytes{0};

void* Allocate(std::size_t size_bytes) {
  std::size_t seen = largest_request_bytes.load(std::memory_order_relaxed);
  while (size_bytes > seen && !largest_request_bytes.compare_exchange_weak(
                                  seen, size_bytes, std::memory_order_relaxed)) {
  }
  if (void* memory = std::malloc(size_bytes == 0 ? 1 : size_bytes)) return memory;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size_bytes) { return Allocate(size_bytes); }
void* operator new[](std::size_t size_bytes) { return Allocate(size_bytes); }
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete[](void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }
void operator delete[](void* memory, std::size_t) noexcept { std::free(memory); }

namespace rio10 {
namespace {

constexpr std::size_t kNewlines = std::size_t{16} << 20;  // 16 Mi blank lines, a 16 KB gzip

TEST(PoseFileMemory, AFileOfNewlinesReservesNothingPerLine) {
  const std::string gzip = Gzip(std::string(kNewlines, '\n'), 9);
  ASSERT_LT(gzip.size(), 20'000u);
  largest_request_bytes = 0;
  const PoseFile file = ParsePoseFile(gzip, "newlines.gz");
  EXPECT_EQ(file.lines, kNewlines);
  EXPECT_EQ(file.problems.at(0).code, "no-poses");
  // The inflated text (16 MiB) and the bounded reserve (2^18 records, about 27 MB) are the
  // largest blocks; one record reserved per newline was 1.9 GB here.
  EXPECT_LE(largest_request_bytes.load(), std::size_t{64} << 20) << largest_request_bytes.load();
}

TEST(PoseFileMemory, WithASplitTheLinesAreRefusedBeforeAnyPerLineWork) {
  const std::string text(kNewlines, '\n');
  PoseFileOptions options;
  options.split_frames = 1000;
  largest_request_bytes = 0;
  const PoseFile file = ParsePoseFile(text, "newlines.txt", options);
  ASSERT_EQ(file.problems.size(), 1u);
  EXPECT_EQ(file.problems[0].code, "too-many-lines");
  EXPECT_LT(largest_request_bytes.load(), std::size_t{1} << 16) << largest_request_bytes.load();
}

}  // namespace
}  // namespace rio10
