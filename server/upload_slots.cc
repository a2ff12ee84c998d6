#include "server/upload_slots.h"

namespace rio10 {

UploadSlots::Slot::Slot(Slot&& other) noexcept : owner_(other.owner_), user_id_(other.user_id_) {
  other.owner_ = nullptr;
}

UploadSlots::Slot::~Slot() {
  if (owner_ != nullptr) owner_->Release(user_id_);
}

std::optional<UploadSlots::Slot> UploadSlots::TryTake(std::int64_t user_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!busy_users_.insert(user_id).second) return std::nullopt;
  return Slot(this, user_id);
}

void UploadSlots::Release(std::int64_t user_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  busy_users_.erase(user_id);
}

}  // namespace rio10
