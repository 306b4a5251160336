#include "sa/logger/block_queue.hpp"

#include <algorithm>
#include <chrono>

namespace sa::logger {

BlockQueue::BlockQueue(size_t block_bytes, size_t limit_bytes)
    : block_bytes_(block_bytes), limit_bytes_(std::max(limit_bytes, block_bytes)) {}

BlockQueue::~BlockQueue() = default;

Block* BlockQueue::acquire(size_t n, bool wait) noexcept {
  std::unique_lock lock(mutex_);
  for (;;) {
    // A free block that is large enough (standard blocks are reused in LIFO order).
    for (size_t i = free_.size(); i-- > 0;) {
      if (free_[i]->capacity >= n) {
        Block* b = free_[i];
        free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(i));
        b->used = 0;
        return b;
      }
    }
    const size_t size = std::max(n, block_bytes_);
    // Release oversized free blocks first if they are what stands in the way.
    if (allocated_ + size > limit_bytes_) {
      for (size_t i = free_.size(); i-- > 0;) {
        if (free_[i]->capacity > block_bytes_) {
          Block* b = free_[i];
          free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(i));
          allocated_ -= b->capacity;
          all_.erase(std::find_if(all_.begin(), all_.end(), [b](const auto& p) { return p.get() == b; }));
        }
      }
    }
    if (allocated_ + size <= limit_bytes_) {
      try {
        auto blk = std::make_unique<Block>();
        blk->data = std::make_unique<std::byte[]>(size);
        blk->capacity = size;
        Block* b = blk.get();
        all_.push_back(std::move(blk));
        allocated_ += size;
        return b;
      } catch (...) {
        if (!wait) return nullptr;
      }
    }
    if (!wait) return nullptr;
    space_cv_.wait_for(lock, std::chrono::milliseconds(100));
  }
}

std::byte* BlockQueue::reserve(size_t n, bool wait) noexcept {
  if (current_ != nullptr && current_->capacity - current_->used >= n) return current_->data.get() + current_->used;
  handoff();
  if (current_ != nullptr) {
    // Empty but too small (a record larger than a block): back to the free list.
    {
      std::lock_guard lock(mutex_);
      free_.push_back(current_);
    }
    current_ = nullptr;
  }
  current_ = acquire(n, wait);
  if (current_ == nullptr) return nullptr;
  return current_->data.get();
}

void BlockQueue::commit(size_t n) noexcept {
  if (current_ != nullptr) current_->used += n;
}

void BlockQueue::handoff() noexcept {
  if (current_ == nullptr || current_->used == 0) return;
  {
    std::lock_guard lock(mutex_);
    full_.push_back(current_);
    queued_ += current_->capacity;
    peak_queued_ = std::max(peak_queued_, queued_);
  }
  current_ = nullptr;
  data_cv_.notify_one();
}

void BlockQueue::close() noexcept {
  handoff();
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  data_cv_.notify_all();
}

Block* BlockQueue::pop(int64_t timeout_ns) noexcept {
  std::unique_lock lock(mutex_);
  if (full_.empty() && !closed_ && timeout_ns > 0) {
    data_cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), [this] { return !full_.empty() || closed_; });
  }
  if (full_.empty()) return nullptr;
  Block* b = full_.front();
  full_.pop_front();
  return b;
}

void BlockQueue::recycle(Block* b) noexcept {
  {
    std::lock_guard lock(mutex_);
    queued_ -= std::min(queued_, b->capacity);
    b->used = 0;
    free_.push_back(b);
  }
  space_cv_.notify_one();
}

bool BlockQueue::closed_and_empty() const noexcept {
  std::lock_guard lock(mutex_);
  return closed_ && full_.empty();
}

size_t BlockQueue::queued_bytes() const noexcept {
  std::lock_guard lock(mutex_);
  return queued_;
}

size_t BlockQueue::allocated_bytes() const noexcept {
  std::lock_guard lock(mutex_);
  return allocated_;
}

size_t BlockQueue::peak_queued_bytes() const noexcept {
  std::lock_guard lock(mutex_);
  return peak_queued_;
}

}  // namespace sa::logger
