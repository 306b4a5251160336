// The operator sees the follower only through its perception model: ground-truth fields
// other than the peg pose (contact forces, depth, success flag, ...) must not change what
// the operator does. Real DDS (lockstep, intra-process), real operator component.
#include <gtest/gtest.h>

#include <random>

#include "sa/catalog/catalog.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa;

// Publishes a leader robot state at the ready pose and a ground truth whose peg pose
// moves; with `perturb`, every other ground-truth field is filled with noise.
class FakeWorld final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    perturb_ = p.get_bool("perturb", false);
    rng_.seed(static_cast<uint64_t>(p.get_int("seed", 1)));
    truth_ = ctx.writer(dds::topics::ground_truth());
    leader_ = ctx.writer(dds::topics::leader_robot_state());
  }
  void step(const runtime::TickInfo& t) noexcept override {
    const double s = 1e-9 * static_cast<double>(t.now_ns);
    sa_msg_RobotState r{};
    const auto q = robot_model::panda_ready_q();
    for (int j = 0; j < 7; ++j) r.q[j] = q[j];
    leader_.publish(r, t.now_ns);
    sa_msg_GroundTruth g{};
    g.peg_position_H[0] = 0.01 * std::sin(s);
    g.peg_position_H[1] = 0.005;
    g.peg_position_H[2] = 0.03 - 0.005 * s;
    g.peg_quaternion_H[0] = 1.0;  // pointing down: pi about x
    if (perturb_) {
      std::uniform_real_distribution<double> u(-100, 100);
      g.insertion_depth = u(rng_);
      g.lateral_offset = u(rng_);
      g.tilt = u(rng_);
      for (double& f : g.contact_force) f = u(rng_);
      g.contact_force_norm = u(rng_);
      g.contact_count = 7;
      g.max_penetration = u(rng_);
      g.inserted = true;
    }
    truth_.publish(g, t.now_ns);
  }

 private:
  bool perturb_ = false;
  std::mt19937_64 rng_;
  dds::Writer<sa_msg_GroundTruth> truth_;
  dds::Writer<sa_msg_RobotState> leader_;
};

std::vector<std::array<double, 6>> hand_wrenches(bool perturb, const std::string& extra_params = "") {
  catalog::register_all_components();
  runtime::ComponentRegistry::instance().add({"fake_world", "test", [] { return std::make_unique<FakeWorld>(); }});
  const std::string text = "name: t\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                           "\nprocesses:\n  - name: p\n    components:\n"
                           "      - {type: fake_world, params: {perturb: " + std::string(perturb ? "true" : "false") +
                           "}}\n      - {type: operator, params: {task: C, level: novice, seed: 5" + extra_params + "}}\n";
  runtime::HostOptions o;
  o.install_signal_handlers = false;
  runtime::ProcessHost host(runtime::parse_deployment(text, "t.yaml"), "", o);
  host.configure();
  dds::QosOptions q;
  q.disable_deadline = true;
  q.history_depth = 4096;
  dds::Reader<sa_msg_Wrench> hand(host.participant(), dds::topics::leader_hand_wrench(), q);
  std::vector<std::array<double, 6>> out;
  for (int i = 0; i < 10; ++i) {
    host.run_ticks(300);
    hand.take_each([&](const sa_msg_Wrench& w, const dds_sample_info_t&) {
      out.push_back({w.force[0], w.force[1], w.force[2], w.torque[0], w.torque[1], w.torque[2]});
    });
  }
  return out;
}

TEST(OperatorNode, GroundTruthBeyondThePegPoseDoesNotReachTheOperator) {
  const auto clean = hand_wrenches(false);
  const auto perturbed = hand_wrenches(true);
  ASSERT_GT(clean.size(), 2000u) << "the operator acted";
  double max_force = 0;
  for (const auto& w : clean) max_force = std::max(max_force, std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2]));
  EXPECT_GT(max_force, 0.1) << "and pushed the leader";
  ASSERT_EQ(clean.size(), perturbed.size());
  EXPECT_EQ(clean, perturbed);
}

// One model for every method (SPEC §5): the person, their strategy and their parameters are the
// same; the method reaches them only through what they perceive (the model's own test drives
// it with and without rendered contact). The operator component is not even told the method:
// a deployment that tries is refused, naming the key.
TEST(OperatorNode, IsNotToldTheMethod) {
  try {
    hand_wrenches(false, ", mode: unilateral");
    FAIL() << "an operator told the method was configured";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
}

}  // namespace
