#pragma once
// Link fault injection on a receiving side (tc netem is not available): each sample
// that arrives is dropped with probability `loss`, else delivered after `delay` plus
// a uniform jitter in [0, jitter]. Delivery stays in arrival order (a later sample is
// never delivered before an earlier one), like a keep-last-1 best-effort reader.
// Deterministic for a given seed; fixed capacity, no allocation after construction.
#include <array>
#include <cstddef>
#include <cstdint>
#include <random>

namespace sa::teleop {

struct LinkFaultConfig {
  double delay_s = 0.0;
  double jitter_s = 0.0;
  double loss = 0.0;  // probability in [0, 1]
  uint64_t seed = 1;
  bool active() const { return delay_s > 0 || jitter_s > 0 || loss > 0; }
  void validate() const;  // throws ConfigError
};

template <class T, size_t N = 512>
class DelayLine {
 public:
  explicit DelayLine(LinkFaultConfig c = {}) : c_(c), rng_(c.seed) {}
  void configure(const LinkFaultConfig& c) {
    c_ = c;
    rng_.seed(c.seed);
    head_ = tail_ = count_ = 0;
  }
  const LinkFaultConfig& config() const { return c_; }

  void push(const T& sample, int64_t now_ns) noexcept {
    ++received_;
    if (c_.loss > 0 && uniform_(rng_) < c_.loss) {
      ++dropped_;
      return;
    }
    const double d = c_.delay_s + (c_.jitter_s > 0 ? c_.jitter_s * uniform_(rng_) : 0.0);
    int64_t at = now_ns + static_cast<int64_t>(d * 1e9);
    if (count_ > 0 && at < last_at_) at = last_at_;  // keep arrival order
    last_at_ = at;
    if (count_ == N) {  // full: forget the oldest
      tail_ = (tail_ + 1) % N;
      --count_;
      ++dropped_;
    }
    slots_[head_] = Slot{sample, at};
    head_ = (head_ + 1) % N;
    ++count_;
  }

  // The newest sample due at now_ns (older due ones are skipped); false if none is due.
  bool pop_due(int64_t now_ns, T& out) noexcept {
    bool any = false;
    while (count_ > 0 && slots_[tail_].at <= now_ns) {
      out = slots_[tail_].sample;
      tail_ = (tail_ + 1) % N;
      --count_;
      any = true;
    }
    return any;
  }

  uint64_t received() const { return received_; }
  uint64_t dropped() const { return dropped_; }

 private:
  struct Slot {
    T sample{};
    int64_t at = 0;
  };
  LinkFaultConfig c_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::array<Slot, N> slots_{};
  size_t head_ = 0, tail_ = 0, count_ = 0;
  int64_t last_at_ = 0;
  uint64_t received_ = 0, dropped_ = 0;
};

}  // namespace sa::teleop
