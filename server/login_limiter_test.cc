// The sign-in limiter on its own: the window, the slot an attempt takes before the password is
// checked (parallel attempts), the server-wide cap on checks and the bounded key table.
#include "server/login_limiter.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace rio10 {
namespace {

LoginLimits Limits(int max_failures, std::size_t max_keys = 1000, int max_checks = 64) {
  return LoginLimits{max_failures, 900, max_keys, max_checks};
}

TEST(LoginLimiterTest, BlocksAfterTheLimitUntilTheWindowEnds) {
  LoginLimiter limiter(Limits(3));
  for (int i = 0; i < 3; ++i) {
    LoginLimiter::Admission admission = limiter.Admit({"name:ann", "addr:a"}, 1000 + i);
    ASSERT_TRUE(admission.attempt) << i;
    admission.attempt->Failed(1000 + i);
  }
  const LoginLimiter::Admission blocked = limiter.Admit({"name:ann", "addr:b"}, 1010);
  EXPECT_FALSE(blocked.attempt);
  EXPECT_FALSE(blocked.busy);
  EXPECT_EQ(blocked.retry_after_s, 1000 + 900 - 1010);  // the oldest failure leaves the window
  EXPECT_EQ(limiter.BlockedFor("name:ann", 1010), 890);
  EXPECT_EQ(limiter.BlockedFor("addr:b", 1010), 0);
  EXPECT_TRUE(limiter.Admit({"name:ann"}, 1900).attempt) << "the oldest failure has expired";
}

TEST(LoginLimiterTest, ARefusalOrACheckInsertsNoKey) {
  LoginLimiter limiter(Limits(1));
  limiter.Admit({"addr:a"}, 0).attempt->Failed(0);
  ASSERT_EQ(limiter.tracked_keys(), 1u);
  for (int i = 0; i < 1000; ++i) {
    const std::string name = "name:u" + std::to_string(i);
    EXPECT_FALSE(limiter.Admit({"addr:a", name}, 1).attempt);
    EXPECT_EQ(limiter.BlockedFor(name, 1), 0);
  }
  EXPECT_EQ(limiter.tracked_keys(), 1u);
}

TEST(LoginLimiterTest, SuccessForgetsTheAccountButNotTheAddress) {
  LoginLimiter limiter(Limits(2));
  limiter.Admit({"name:ann", "addr:a"}, 0).attempt->Failed(0);
  limiter.Admit({"name:ann", "addr:a"}, 1).attempt->Succeeded();
  EXPECT_EQ(limiter.BlockedFor("name:ann", 2), 0);
  limiter.Admit({"name:ben", "addr:a"}, 2).attempt->Failed(2);
  EXPECT_GT(limiter.BlockedFor("addr:a", 3), 0) << "two failures from this address";
  // An attempt dropped unresolved (a database error) gives its slot back uncounted.
  LoginLimiter fresh(Limits(1));
  { LoginLimiter::Admission dropped = fresh.Admit({"name:ann"}, 0); }
  EXPECT_EQ(fresh.BlockedFor("name:ann", 0), 0);
  EXPECT_EQ(fresh.tracked_keys(), 0u);
}

// The finding: 38 of 40 parallel wrong passwords were checked against a limit of 5.
TEST(LoginLimiterTest, ParallelAttemptsGetAtMostTheLimitOfSlots) {
  LoginLimiter limiter(Limits(5));
  constexpr int kThreads = 40;
  std::mutex mutex;
  std::condition_variable all_tried;
  int tried = 0;
  std::atomic<int> admitted{0};
  std::atomic<int> waiting_in_flight{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&] {
      LoginLimiter::Admission admission = limiter.Admit({"name:ann", "addr:x"}, 100);
      if (admission.attempt) ++admitted;
      if (!admission.attempt && admission.retry_after_s == 1) ++waiting_in_flight;
      // Every attempt stays in flight until all threads have tried.
      std::unique_lock<std::mutex> lock(mutex);
      ++tried;
      all_tried.notify_all();
      all_tried.wait(lock, [&] { return tried == kThreads; });
      lock.unlock();
      if (admission.attempt) admission.attempt->Failed(100);
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(admitted.load(), 5);
  EXPECT_EQ(waiting_in_flight.load(), kThreads - 5) << "refused while the 5 were in flight";
  EXPECT_EQ(limiter.BlockedFor("name:ann", 100), 900);
}

TEST(LoginLimiterTest, ChecksInFlightAreCappedServerWide) {
  LoginLimiter limiter(Limits(5, 1000, /*max_checks=*/2));
  LoginLimiter::Admission first = limiter.Admit({"name:a"}, 0);
  LoginLimiter::Admission second = limiter.Admit({"name:b"}, 0);
  ASSERT_TRUE(first.attempt && second.attempt);
  const LoginLimiter::Admission third = limiter.Admit({"name:c"}, 0);
  EXPECT_FALSE(third.attempt);
  EXPECT_TRUE(third.busy);
  EXPECT_EQ(third.retry_after_s, 1);
  EXPECT_EQ(limiter.tracked_keys(), 2u) << "a busy refusal inserts nothing";
  first.attempt->Failed(0);
  EXPECT_TRUE(limiter.Admit({"name:c"}, 0).attempt);
}

// The finding: an entry per attacker-chosen name, RSS +240 MB for 7,000 refused requests.
TEST(LoginLimiterTest, TheTableStaysBoundedAfter100kDistinctKeys) {
  LoginLimiter limiter(Limits(1, /*max_keys=*/1000));
  for (int i = 0; i < 100'000; ++i) {
    LoginLimiter::Admission admission = limiter.Admit({"name:u" + std::to_string(i)}, 0);
    ASSERT_TRUE(admission.attempt) << i;
    admission.attempt->Failed(0);
  }
  EXPECT_EQ(limiter.tracked_keys(), 1000u);
  // The most recently used keys are kept (still blocked), the oldest were dropped.
  EXPECT_GT(limiter.BlockedFor("name:u99999", 0), 0);
  EXPECT_GT(limiter.BlockedFor("name:u99000", 0), 0);
  EXPECT_EQ(limiter.BlockedFor("name:u98999", 0), 0);
  EXPECT_EQ(limiter.BlockedFor("name:u0", 0), 0);
  // Keys whose failures left the window are dropped as the table is used.
  for (int i = 0; i < 600; ++i) limiter.Admit({"addr:late"}, 10'000).attempt->Succeeded();
  EXPECT_EQ(limiter.tracked_keys(), 0u);
}

}  // namespace
}  // namespace rio10
