// Closed loop in lockstep: simulated leader + scripted hand, both controllers, the ODE
// follower. Expectations are physical (tracking error, contact force felt at the leader),
// computed independently of the controllers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sa/catalog/catalog.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa;
using robot_model::Vector7;

struct Loop {
  std::unique_ptr<runtime::ProcessHost> host;
  dds::Reader<sa_msg_JointState> leader, follower;
  dds::Reader<sa_msg_FeedbackTorque> feedback;
  dds::Reader<sa_msg_GroundTruth> truth;
  dds::Reader<sa_msg_EePose> leader_pose, follower_pose;
  sa_msg_JointState l{}, f{};
  sa_msg_FeedbackTorque fb{};
  sa_msg_GroundTruth gt{};
  sa_msg_EePose lp{}, fp{};

  void run(int ticks) {
    host->run_ticks(static_cast<uint64_t>(ticks));
    leader.take_latest(l);
    follower.take_latest(f);
    feedback.take_latest(fb);
    truth.take_latest(gt);
    leader_pose.take_latest(lp);
    follower_pose.take_latest(fp);
  }
};

std::string deployment(const std::string& mode, const std::string& waypoints, const std::string& extra_follower = "",
                       const std::string& extra_leader = "", const std::string& start = "[0, 0, 40]") {
  return "name: t\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
         "\nprocesses:\n  - name: p\n    components:\n"
         "      - {type: follower_sim, params: {task: C, noiseless: true, start: {offset_mm: " + start + "}}}\n"
         "      - {type: leader_sim, params: {task: C, noiseless: true, start: {offset_mm: " + start + "}}}\n"
         "      - {type: scripted_hand, params: {task: C, waypoints: " + waypoints + "}}\n"
         "      - {type: leader_control, params: {task: C, mode: " + mode + extra_leader + "}}\n"
         "      - {type: follower_control, params: {task: C, mode: " + mode + extra_follower + "}}\n";
}

std::unique_ptr<Loop> make_loop(const std::string& text) {
  catalog::register_all_components();
  auto loop = std::make_unique<Loop>();
  runtime::HostOptions o;
  o.install_signal_handlers = false;
  loop->host = std::make_unique<runtime::ProcessHost>(runtime::parse_deployment(text, "test.yaml"), "", o);
  loop->host->configure();
  auto& p = loop->host->participant();
  dds::QosOptions q;
  q.disable_deadline = true;
  loop->leader = dds::Reader<sa_msg_JointState>(p, dds::topics::leader_joint_state(), q);
  loop->follower = dds::Reader<sa_msg_JointState>(p, dds::topics::follower_joint_state(), q);
  loop->feedback = dds::Reader<sa_msg_FeedbackTorque>(p, dds::topics::follower_feedback_torque(), q);
  loop->truth = dds::Reader<sa_msg_GroundTruth>(p, dds::topics::ground_truth(), q);
  loop->leader_pose = dds::Reader<sa_msg_EePose>(p, dds::topics::leader_ee_pose(), q);
  loop->follower_pose = dds::Reader<sa_msg_EePose>(p, dds::topics::follower_ee_pose(), q);
  return loop;
}

double max_joint_error(const sa_msg_JointState& a, const sa_msg_JointState& b) {
  double e = 0;
  for (int j = 0; j < 7; ++j) e = std::max(e, std::abs(a.q[j] - b.q[j]));
  return e;
}

TEST(TeleopLoop, FollowerTracksLeaderInFreeSpace) {
  auto loop = make_loop(deployment("bilateral",
                                   "[{t: 0, offset_mm: [0, 0, 40]}, {t: 2, offset_mm: [40, 0, 60]},"
                                   " {t: 4, offset_mm: [40, 40, 60]}, {t: 5, offset_mm: [40, 40, 60]}]"));
  double max_err = 0, max_cart = 0;
  for (int i = 0; i < 50; ++i) {
    loop->run(100);
    max_err = std::max(max_err, max_joint_error(loop->l, loop->f));
    Eigen::Vector3d pl(loop->lp.position), pf(loop->fp.position);
    max_cart = std::max(max_cart, (pl - pf).norm());
  }
  Eigen::Vector3d pl(loop->lp.position), pf(loop->fp.position);
  const double steady = (pl - pf).norm();
  std::printf("free space: max joint error %.4f rad, max EE distance %.2f mm, steady %.3f mm\n", max_err,
              1e3 * max_cart, 1e3 * steady);
  EXPECT_LT(steady, 0.5e-3);
  EXPECT_LT(max_cart, 5e-3);
  // The leader really moved (the hand pulled it ~57 mm).
  EXPECT_GT(std::abs(loop->lp.position[0] - 0.5) + std::abs(loop->lp.position[1]), 0.05);
}

}  // namespace
