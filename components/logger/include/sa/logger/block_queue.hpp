#pragma once
// Single-producer / single-consumer queue of byte blocks between the logger's take loop
// and its writer thread. The producer appends records to its current block and hands
// full blocks (or, on request, partly filled ones) to the consumer, which returns them
// for reuse, so that a steady recording allocates nothing. Memory is bounded by
// `limit_bytes`; when it is reached the producer either waits for the consumer or the
// record is refused (counted as dropped by the caller).
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

namespace sa::logger {

struct Block {
  std::unique_ptr<std::byte[]> data;
  size_t capacity = 0;
  size_t used = 0;
};

class BlockQueue {
 public:
  BlockQueue(size_t block_bytes, size_t limit_bytes);
  ~BlockQueue();
  BlockQueue(const BlockQueue&) = delete;
  BlockQueue& operator=(const BlockQueue&) = delete;

  // Producer: room for n contiguous bytes in the current block, then commit(n). With
  // `wait` the call blocks while the memory limit is reached; without it, it returns
  // nullptr. Records larger than a block get a block of their own.
  std::byte* reserve(size_t n, bool wait) noexcept;
  void commit(size_t n) noexcept;
  // Producer: hands the current block to the consumer if it holds anything.
  void handoff() noexcept;
  // Producer: no more data; the consumer drains what is queued, then pop() returns null.
  void close() noexcept;

  // Consumer: the next block, or nullptr after `timeout_ns` or once closed and empty.
  Block* pop(int64_t timeout_ns) noexcept;
  void recycle(Block* b) noexcept;
  bool closed_and_empty() const noexcept;

  size_t queued_bytes() const noexcept;      // handed off, not yet recycled
  size_t allocated_bytes() const noexcept;
  size_t peak_queued_bytes() const noexcept;

 private:
  Block* acquire(size_t n, bool wait) noexcept;  // with mutex_ not held

  const size_t block_bytes_;
  const size_t limit_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable data_cv_;   // consumer waits for blocks
  std::condition_variable space_cv_;  // producer waits for free memory
  std::deque<Block*> full_;
  std::vector<Block*> free_;
  std::vector<std::unique_ptr<Block>> all_;
  Block* current_ = nullptr;  // producer-owned
  size_t allocated_ = 0;
  size_t queued_ = 0;
  size_t peak_queued_ = 0;
  bool closed_ = false;
};

}  // namespace sa::logger
