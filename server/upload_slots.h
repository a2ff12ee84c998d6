// One upload per user at a time in this server process: while an upload of a user is being
// received and validated, another one of the same user is refused at once (429
// `upload_in_progress`), so one account cannot multiply the memory and CPU of validation by
// sending uploads in parallel. Uploads of different users proceed in parallel.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <unordered_set>

namespace rio10 {

class UploadSlots {
 public:
  // Held by one upload; gives the user's slot back when destroyed.
  class Slot {
   public:
    Slot(Slot&& other) noexcept;
    Slot& operator=(Slot&&) = delete;
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot();

   private:
    friend class UploadSlots;
    Slot(UploadSlots* owner, std::int64_t user_id) : owner_(owner), user_id_(user_id) {}
    UploadSlots* owner_;
    std::int64_t user_id_;
  };

  // The user's slot, or nullopt while another upload of the user holds it.
  std::optional<Slot> TryTake(std::int64_t user_id);

 private:
  void Release(std::int64_t user_id);
  std::mutex mutex_;
  std::unordered_set<std::int64_t> busy_users_;
};

}  // namespace rio10
