// Rendered frames lent to one render at a time and taken back, so that a caller rendering frame
// after frame (the two renders of every `rio10 stats` frame) reuses the image buffers instead of
// allocating and faulting in fresh ones (RenderScene::Render into a frame, render/render_scene.h).
// Thread-safe; leases are independent, so a TBB task that nests another (a worker waiting in a
// render's parallel_for may run the next frame) simply takes another frame.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "render/render_scene.h"

namespace rio10 {

class RenderedFramePool {
 public:
  // Holds frames given back up to `max_kept`; more are freed on return.
  explicit RenderedFramePool(std::size_t max_kept) : max_kept_(max_kept) {}

  class Lease {
   public:
    Lease(RenderedFramePool& pool, std::unique_ptr<RenderedFrame> frame)
        : pool_(&pool), frame_(std::move(frame)) {}
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease() {
      if (frame_ != nullptr) pool_->GiveBack(std::move(frame_));
    }
    RenderedFrame& frame() const { return *frame_; }

   private:
    RenderedFramePool* pool_;
    std::unique_ptr<RenderedFrame> frame_;
  };

  // A frame rendered into before (its images hold stale pixels) or a new, empty one.
  Lease Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return Lease(*this, std::make_unique<RenderedFrame>());
    std::unique_ptr<RenderedFrame> frame = std::move(free_.back());
    free_.pop_back();
    return Lease(*this, std::move(frame));
  }

 private:
  void GiveBack(std::unique_ptr<RenderedFrame> frame) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < max_kept_) free_.push_back(std::move(frame));
  }

  std::size_t max_kept_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<RenderedFrame>> free_;
};

}  // namespace rio10
