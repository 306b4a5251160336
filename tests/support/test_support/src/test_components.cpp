#include "sa/test/test_components.hpp"

#include <cmath>
#include <random>

#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/registry.hpp"

namespace sa::test {

std::vector<std::string>& lifecycle_log() {
  static std::vector<std::string> log;
  return log;
}

namespace {

class Chirp final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    name_ = ctx.name();
    seed_ = static_cast<uint64_t>(p.get_int("seed", 1, 0));
    freq_hz_ = p.get("freq_hz", 2.0, 0.0, 100.0);
    out_ = ctx.writer(dds::topics::leader_joint_state());
    in_ = ctx.reader(dds::topics::follower_joint_state());
    lifecycle_log().push_back(name_ + ":configure");
  }
  void activate() override {
    rng_.seed(seed_);
    acc_ = 0.0;
    lifecycle_log().push_back(name_ + ":activate");
  }
  void step(const runtime::TickInfo& t) noexcept override {
    sa_msg_JointState back{};
    if (in_.take_latest(back) > 0) acc_ += back.q[0];
    sa_msg_JointState s{};
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    for (int j = 0; j < 7; ++j) {
      s.q[j] = std::sin(2 * M_PI * freq_hz_ * 1e-9 * static_cast<double>(t.now_ns) + j) + u(rng_) + 1e-3 * acc_;
      s.dq[j] = static_cast<double>(t.index);
    }
    out_.publish(s, t.now_ns);
  }
  void deactivate() override { lifecycle_log().push_back(name_ + ":deactivate"); }
  void shutdown() override { lifecycle_log().push_back(name_ + ":shutdown"); }
  void report(runtime::StatusReport& r) const noexcept override { r.counter("published", static_cast<int64_t>(out_.sequence())); }

 private:
  std::string name_;
  uint64_t seed_ = 1;
  double freq_hz_ = 2.0;
  double acc_ = 0.0;
  std::mt19937_64 rng_;
  dds::Writer<sa_msg_JointState> out_;
  dds::Reader<sa_msg_JointState> in_;
};

class Echo final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    name_ = ctx.name();
    gain_ = p.get("gain", 0.5, -10.0, 10.0);
    seed_ = static_cast<uint64_t>(p.get_int("seed", 7, 0));
    in_ = ctx.reader(dds::topics::leader_joint_state());
    out_ = ctx.writer(dds::topics::follower_joint_state());
    lifecycle_log().push_back(name_ + ":configure");
  }
  void activate() override {
    rng_.seed(seed_);
    lifecycle_log().push_back(name_ + ":activate");
  }
  void step(const runtime::TickInfo& t) noexcept override {
    sa_msg_JointState in{};
    if (in_.take_latest(in) == 0) return;
    std::normal_distribution<double> n(0.0, 1e-4);
    sa_msg_JointState out{};
    for (int j = 0; j < 7; ++j) out.q[j] = gain_ * in.q[j] + n(rng_);
    out_.publish(out, t.now_ns);
  }
  void deactivate() override { lifecycle_log().push_back(name_ + ":deactivate"); }
  void shutdown() override { lifecycle_log().push_back(name_ + ":shutdown"); }

 private:
  std::string name_;
  double gain_ = 0.5;
  uint64_t seed_ = 7;
  std::mt19937_64 rng_;
  dds::Reader<sa_msg_JointState> in_;
  dds::Writer<sa_msg_JointState> out_;
};

}  // namespace

void register_test_components() {
  auto& r = runtime::ComponentRegistry::instance();
  r.add({"test_chirp", "test signal source", [] { return std::make_unique<Chirp>(); }});
  r.add({"test_echo", "test echo", [] { return std::make_unique<Echo>(); }});
}

}  // namespace sa::test
