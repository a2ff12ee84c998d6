#include "server/upload_slots.h"

#include <gtest/gtest.h>

#include <utility>

namespace rio10 {
namespace {

TEST(UploadSlots, OnePerUserReleasedWhenTheHolderEnds) {
  UploadSlots slots;
  std::optional<UploadSlots::Slot> ann = slots.TryTake(1);
  ASSERT_TRUE(ann.has_value());
  EXPECT_FALSE(slots.TryTake(1).has_value());  // ann's second upload
  EXPECT_TRUE(slots.TryTake(2).has_value());   // ben in parallel (released at once)
  EXPECT_TRUE(slots.TryTake(2).has_value());
  std::optional<UploadSlots::Slot> moved = std::move(ann);
  ann.reset();  // a moved-from slot releases nothing
  EXPECT_FALSE(slots.TryTake(1).has_value());
  moved.reset();
  EXPECT_TRUE(slots.TryTake(1).has_value());
}

}  // namespace
}  // namespace rio10
