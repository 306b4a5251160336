// Closed loop in lockstep: simulated leader + scripted hand, both controllers, the ODE
// follower. Expectations are physical (tracking error, contact force felt at the leader),
// computed independently of the controllers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sa/catalog/catalog.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/task/task.hpp"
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
                       const std::string& extra_leader = "", const std::string& start = "[0, 0, 40]",
                       const std::string& extra_sim = "") {
  return "name: t\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
         "\nprocesses:\n  - name: p\n    components:\n"
         "      - {type: follower_sim, params: {task: C, noiseless: true, start: {offset_mm: " + start + "}" + extra_sim +
         "}}\n"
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



// The wrench (base frame, at the EE) whose joint-space image is tau: (J J^T)^-1 J tau.
robot_model::Vector6 wrench_from_torque(const double* q, const Vector7& tau, bool ee_frame = false) {
  static robot_model::RobotModel model = [] {
    robot_model::RobotModel m(robot_model::panda_description());
    m.set_tool(sa::task::load_task("C").peg_tool().F_T_EE);
    return m;
  }();
  robot_model::ModelData d;
  model.jacobians(Eigen::Map<const Vector7>(q), d);
  const robot_model::Jacobian& J = ee_frame ? d.J_EE : d.J_O;
  return (J * J.transpose()).ldlt().solve(J * tau);
}

// Leader pushed down so that the follower's peg lands on the top surface 8 mm beside the hole.
const char* kPressBeside =
    "[{t: 0, offset_mm: [8, 0, 40]}, {t: 1.5, offset_mm: [8, 0, 2]}, {t: 2.0, offset_mm: [8, 0, -5], push_n: 8},"
    " {t: 4.0, offset_mm: [8, 0, -5], push_n: 8}]";

const char* kPressLightly =
    "[{t: 0, offset_mm: [8, 0, 40]}, {t: 1.5, offset_mm: [8, 0, 2]}, {t: 2.0, offset_mm: [8, 0, -1.5]},"
    " {t: 4.0, offset_mm: [8, 0, -1.5]}]";

struct ContactFeel {
  Eigen::Vector3d felt, truth;
  double depth;
};

ContactFeel press_and_feel(const std::string& mode) {
  // Unilateral: no feedback stops the hand, so press only lightly (the follower's joint
  // impedance would otherwise hit the safety force limit).
  auto loop = make_loop(deployment(mode, mode == "unilateral" ? kPressLightly : kPressBeside, "", "", "[8, 0, 40]"));
  for (int i = 0; i < 40; ++i) {
    loop->run(100);
    if (std::getenv("SA_TEST_VERBOSE")) {
      std::printf("t=%.1f leader z %.4f follower z %.4f depth %.3f mm contacts %u force %.2f\n", 0.1 * (i + 1),
                  loop->lp.position[2], loop->fp.position[2], 1e3 * loop->gt.insertion_depth, loop->gt.contact_count,
                  loop->gt.contact_force_norm);
    }
  }
  // Average over 0.5 s of the settled contact.
  Eigen::Vector3d felt = Eigen::Vector3d::Zero(), truth = Eigen::Vector3d::Zero();
  for (int i = 0; i < 50; ++i) {
    loop->run(10);
    felt += wrench_from_torque(loop->l.q, Eigen::Map<const Vector7>(loop->fb.tau)).head<3>();
    truth += Eigen::Vector3d(loop->gt.contact_force);
  }
  return {felt / 50, truth / 50, loop->gt.insertion_depth};
}

TEST(TeleopLoop, LeaderFeelsTheContactInBilateralAndSharedButNotUnilateral) {
  for (const std::string mode : {"bilateral", "shared", "unilateral"}) {
    const ContactFeel c = press_and_feel(mode);
    std::printf("%-10s true contact force (%.2f %.2f %.2f) N, felt at the leader (%.2f %.2f %.2f) N, depth %.2f mm\n",
                mode.c_str(), c.truth.x(), c.truth.y(), c.truth.z(), c.felt.x(), c.felt.y(), c.felt.z(), 1e3 * c.depth);
    EXPECT_LE(c.depth, 0.0) << "the peg rests on the surface beside the hole";
    EXPECT_GT(c.truth.z(), mode == "unilateral" ? 1.0 : 5.0) << "the follower presses on the surface";
    if (mode == "unilateral") {
      EXPECT_LT(c.felt.norm(), 1e-9);
    } else {
      // Within 10 % of the true contact force (sensing is noiseless; the residual is the
      // feedback low-pass and friction in the estimate of a moving contact).
      EXPECT_NEAR(c.felt.z(), c.truth.z(), 0.1 * c.truth.z());
      EXPECT_LT((c.felt - c.truth).norm(), 0.1 * c.truth.norm() + 0.3);
    }
  }
}

TEST(TeleopLoop, DISABLED_ContactTrace) {
  auto loop = make_loop(deployment("bilateral", kPressBeside, "", "", "[8, 0, 40]"));
  loop->run(3000);
  for (int i = 0; i < 200; ++i) {
    loop->run(1);
    std::printf("%d depth %.4f mm contacts %u force %.2f  fz_fb %.2f tilt %.3f deg\n", i, 1e3 * loop->gt.insertion_depth,
                loop->gt.contact_count, loop->gt.contact_force_norm,
                wrench_from_torque(loop->l.q, Eigen::Map<const Vector7>(loop->fb.tau))[2], loop->gt.tilt * 57.3);
  }
}

TEST(TeleopLoop, SharedModeKeepsTheSkillsRotationsOutOfTheFeedback) {
  auto loop = make_loop(deployment("shared", kPressBeside, "", "", "[8, 0, 40]"));
  sa::dds::Reader<sa_msg_Wrench> ee_wrench(loop->host->participant(), sa::dds::topics::follower_ee_wrench(),
                                           [] { sa::dds::QosOptions q; q.disable_deadline = true; return q; }());
  loop->run(3000);
  // Both averaged over 0.5 s of settled contact: the feedback uses the low-passed f_ext.
  robot_model::Vector6 f_ext = robot_model::Vector6::Zero(), fed = robot_model::Vector6::Zero();
  for (int i = 0; i < 500; ++i) {
    loop->run(1);
    sa_msg_Wrench w{};
    ee_wrench.take_latest(w);
    robot_model::Vector6 f;
    f << w.force[0], w.force[1], w.force[2], w.torque[0], w.torque[1], w.torque[2];
    f_ext += f / 500;
    // What the leader receives, as an EE-frame wrench of the follower.
    fed += wrench_from_torque(loop->f.q, Eigen::Map<const Vector7>(loop->fb.tau), true) / 500;
  }
  std::printf("f_ext (EE) = [%.2f %.2f %.2f | %.3f %.3f %.3f], fed back = [%.2f %.2f %.2f | %.3f %.3f %.3f]\n",
              f_ext[0], f_ext[1], f_ext[2], f_ext[3], f_ext[4], f_ext[5], fed[0], fed[1], fed[2], fed[3], fed[4], fed[5]);
  ASSERT_GT(f_ext.head<3>().norm(), 5.0);
  ASSERT_GT(f_ext.segment<2>(3).norm(), 0.05) << "the contact off the peg axis has a moment to filter";
  EXPECT_NEAR(fed[3], 0.0, 0.02);
  EXPECT_NEAR(fed[4], 0.0, 0.02);
  for (int i : {0, 1, 2}) EXPECT_NEAR(fed[i], f_ext[i], 0.05 * f_ext.head<3>().norm()) << i;
  EXPECT_NEAR(fed[5], f_ext[5], 0.01);
}


double tilt_deg(const sa_msg_EePose& p) {
  const Eigen::Quaterniond q(p.quaternion[3], p.quaternion[0], p.quaternion[1], p.quaternion[2]);
  const Eigen::Vector3d z = q.toRotationMatrix().col(2);
  return std::acos(std::clamp(z.dot(Eigen::Vector3d(0, 0, -1)), -1.0, 1.0)) * 180.0 / M_PI;
}
double yaw_deg(const sa_msg_EePose& p) {
  const Eigen::Quaterniond q(p.quaternion[3], p.quaternion[0], p.quaternion[1], p.quaternion[2]);
  const Eigen::Vector3d x = q.toRotationMatrix().col(0);
  return std::atan2(x.y(), x.x()) * 180.0 / M_PI;
}

// Both arms in shared mode on `task`, started at `start` (follower_sim/leader_sim start:
// map), a scripted hand with `hand` (waypoints and grip), and `extra` component lines.
std::string shared_graph(const std::string& task, const std::string& start, const std::string& hand,
                         const std::string& extra = "") {
  return "name: t\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
         "\nprocesses:\n  - name: p\n    components:\n"
         "      - {type: follower_sim, params: {task: " + task + ", noiseless: true, start: " + start + "}}\n"
         "      - {type: leader_sim, params: {task: " + task + ", noiseless: true, start: " + start + "}}\n"
         "      - {type: scripted_hand, params: {task: " + task + ", waypoints: " + hand + "}}\n"
         "      - {type: leader_control, params: {task: " + task + ", mode: shared}}\n"
         "      - {type: follower_control, params: {task: " + task + ", mode: shared}}\n" + extra;
}

TEST(TeleopLoop, VirtualFixtureAlignsATiltedLeaderAndLeavesTranslationAndYawFree) {
  // Both arms start tilted 10 deg; the hand pulls 30 mm sideways and turns the tool 20 deg
  // about the axis, holding neither tilt (its x/y rotational stiffness is zero).
  const std::string hand = "[{t: 0, offset_mm: [0, 0, 60]}, {t: 3, offset_mm: [30, 0, 60]}, {t: 6, offset_mm: [30, 0, 60]}], "
                           "rot_stiffness: [0, 0, 2], rot_damping: [0.2, 0.2, 0.2], yaw_deg: 20";
  const std::string text = shared_graph("C", "{offset_mm: [0, 0, 60], tilt_deg: [10, 0]}", hand);
  auto loop = make_loop(text);
  loop->run(2);
  const double yaw0 = yaw_deg(loop->lp);
  std::printf("start: leader tilt %.2f deg\n", tilt_deg(loop->lp));
  EXPECT_GT(tilt_deg(loop->lp), 9.0);
  loop->run(5998);
  const Eigen::Vector3d p_leader(loop->lp.position);
  const Eigen::Vector3d target = task::load_task("C").O_T_H * Eigen::Vector3d(0.03, 0, 0.06);
  std::printf("after 6 s: leader tilt %.3f deg, follower tilt %.3f deg, position error %.2f mm, yaw %.1f -> %.1f deg\n",
              tilt_deg(loop->lp), tilt_deg(loop->fp), 1e3 * (p_leader - target).norm(), yaw0, yaw_deg(loop->lp));
  EXPECT_LT(tilt_deg(loop->lp), 0.5);
  EXPECT_LT(tilt_deg(loop->fp), 0.5);
  // Translation followed the hand (its spring leaves a few mm against gravity compensation residue).
  EXPECT_LT((p_leader - target).norm(), 3e-3);
  // Rotation about the axis followed the hand's yaw target (20 deg in the hole frame, whose
  // x is the base x): the fixture does not hold it.
  EXPECT_LT(std::abs(std::remainder(yaw_deg(loop->lp) - 20.0, 360.0)), 1.0) << yaw_deg(loop->lp);
  EXPECT_GT(std::abs(yaw_deg(loop->lp) - yaw0), 10.0) << "the tool turned about its axis";
}


TEST(TeleopLoop, ForANonRoundPegTheFixtureAlsoTurnsTheYawToTheNearestOrientationTheHoleAccepts) {
  // Task D (a 35 x 25 mm cuboid: two accepted yaws, 0 and 180 deg): the hand turns the tool
  // 25 deg about the axis with a light grip on the yaw (0.5 Nm/rad); the fixture's 10 Nm/rad
  // brings it back to within 25 * 0.5 / 10.5 = 1.2 deg of the hole's x axis. On task C
  // (round), the same hand turns the tool freely (the test above).
  const std::string hand = "[{t: 0, offset_mm: [0, 0, 60]}, {t: 6, offset_mm: [0, 0, 60]}], "
                           "rot_stiffness: [0, 0, 0.5], rot_damping: [0.2, 0.2, 0.2], yaw_deg: 25";
  const std::string text = shared_graph("D", "{offset_mm: [0, 0, 60]}", hand);
  auto loop = make_loop(text);
  loop->run(6000);
  const double yaw = std::remainder(yaw_deg(loop->lp), 180.0), yaw_f = std::remainder(yaw_deg(loop->fp), 180.0);
  std::printf("after 6 s: leader yaw %.2f deg, follower yaw %.2f deg (mod 180; the hand asks for 25)\n", yaw, yaw_f);
  EXPECT_LT(std::abs(yaw), 2.0);
  EXPECT_LT(std::abs(yaw_f), 2.0);
  EXPECT_LT(tilt_deg(loop->lp), 0.5);
}


// Non-round pegs enter with the fixture on (issue 15): the hand holds the tool 1 deg off the
// hole's yaw with a light grip (0.5 Nm/rad) and lowers it 30 mm through the mouth. D's
// cuboid (35 x 25 mm, 0.10 mm clearance) and E's hexagon (0.05 mm) accept a yaw only to about
// clearance / half-diagonal (0.13 deg for D) but their 45 deg chamfers take a corner error of
// up to the chamfer width (1 deg moves D's corners 0.38 mm, inside its 0.5 mm chamfer): the
// fixture turns the tool onto the accepted yaw and the peg goes in.
void enters_with_the_fixture(const std::string& task) {
  SCOPED_TRACE("task " + task);
  const std::string hand = "[{t: 0, offset_mm: [0, 0, 8]}, {t: 2, offset_mm: [0, 0, 8]}, {t: 6, offset_mm: [0, 0, -25]}, "
                           "{t: 9, offset_mm: [0, 0, -25]}], rot_stiffness: [0, 0, 0.5], rot_damping: [0.2, 0.2, 0.2], "
                           "yaw_deg: 1";
  auto loop = make_loop(shared_graph(task, "{offset_mm: [0, 0, 8]}", hand));
  loop->run(9000);
  const double success = task::load_task(task).success_depth;
  std::printf("%s: depth %.2f mm after 9 s (success at %.1f mm), yaw %.2f deg (mod the hole's symmetry), "
              "contact force at the end %.1f N\n", task.c_str(), 1e3 * loop->gt.insertion_depth, 1e3 * success,
              yaw_deg(loop->fp), loop->gt.contact_force_norm);
  EXPECT_TRUE(loop->gt.in_bore);
  EXPECT_GT(loop->gt.insertion_depth, 0.5 * success);
}

TEST(TeleopLoop, NonRoundPegsWithAYawErrorInsideTheChamfersReachEnterWithTheFixtureOn) {
  enters_with_the_fixture("D");
  enters_with_the_fixture("E");
}

// The wiggle rocks by an angle: the skill library turns angle_rx / angle_ry into torque
// through the tip stiffness follower_control publishes, and the follower's tip, free in the
// air, rocks by that angle about both EE axes although the arm is several times stiffer
// about one than the other. Measured as half the peak-to-peak rotation about EE x and y
// from the mean orientation over the last 4 s (two Lissajous periods); eta = 1 from here.
void wiggle_angle_on(const std::string& task) {
  SCOPED_TRACE("task " + task);
  constexpr double kAngleDeg = 0.3;
  const std::string text = shared_graph(
      task, "{offset_mm: [0, 0, 60]}", "[{t: 0, offset_mm: [0, 0, 60]}, {t: 7, offset_mm: [0, 0, 60]}]",
      "      - {type: skill_library, params: {activation: always, skills: {wiggle: {angle_rx: 0.3, angle_ry: 0.3}}}}\n");
  auto loop = make_loop(text);
  dds::Writer<sa_msg_AutonomyLevel> eta(loop->host->participant(), dds::topics::autonomy_level());
  std::vector<Eigen::Quaterniond> poses;
  double k_xx = 0, k_yy = 0;
  for (int i = 0; i < 7000; ++i) {
    sa_msg_AutonomyLevel a{};
    a.eta = 1.0;
    eta.publish(a, 0);
    loop->run(1);
    const auto& p = loop->fp;
    if (i >= 3000) poses.emplace_back(p.quaternion[3], p.quaternion[0], p.quaternion[1], p.quaternion[2]);
    k_xx = p.tip_rot_stiffness[0];
    k_yy = p.tip_rot_stiffness[3];
  }
  ASSERT_FALSE(poses.empty());
  // Mean orientation (small spread: the normalised quaternion mean), then the rotation
  // vector of each sample from it in the EE frame.
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (const auto& q : poses) sum += (q.dot(poses.front()) < 0 ? -1.0 : 1.0) * q.coeffs();
  const Eigen::Quaterniond mean(Eigen::Vector4d(sum.normalized()));
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& q : poses) {
    const Eigen::AngleAxisd d(mean.inverse() * q);
    const Eigen::Vector3d r = d.angle() * d.axis();
    lo = lo.cwiseMin(r.head<2>());
    hi = hi.cwiseMax(r.head<2>());
  }
  const Eigen::Vector2d amplitude_deg = 0.5 * (hi - lo) * 180.0 / M_PI;
  std::printf("%s: commanded %.2f deg about rx and ry; rocked %.3f deg about rx, %.3f deg about ry (tip stiffness "
              "%.0f / %.0f Nm/rad)\n",
              task.c_str(), kAngleDeg, amplitude_deg.x(), amplitude_deg.y(), k_xx, k_yy);
  EXPECT_NEAR(amplitude_deg.x(), kAngleDeg, 0.2 * kAngleDeg);
  EXPECT_NEAR(amplitude_deg.y(), kAngleDeg, 0.2 * kAngleDeg);
}

TEST(TeleopLoop, TheWiggleRocksByTheCommandedAngleAboutBothAxesOnTasksAAndD) {
  wiggle_angle_on("A");
  wiggle_angle_on("D");
}


struct DelayedContact {
  double leader_z_std = 0;      // m, over the last 2 s
  double force_std = 0;         // N, follower contact force over the last 2 s
  double force_max = 0;         // N, over the whole contact phase
  double min_energy = 0;        // J, most negative observed channel energy (TDPA state)
  bool safety_stop = false;
};

// A stiff contact: the peg rigid on the hand and a 1e8 N/m contact (the contact model of the
// machined metal parts this test was written for), so that the delayed loop without TDPA has
// something to chatter against; the task's own parts (PLA, compliant pads) are softer.
DelayedContact delayed_contact(bool tdpa) {
  const std::string link = ", link: {delay_ms: 10}, tdpa: " + std::string(tdpa ? "true" : "false");
  const std::string stiff = ", contact_stiffness: 1e8, contact_damping: 2e4, grasp: {compliant: false}";
  auto loop = make_loop(deployment("bilateral", kPressBeside, link, link, "[8, 0, 40]", stiff));
  sa::dds::QosOptions q;
  q.disable_deadline = true;
  sa::dds::Reader<sa_msg_PassivityState> lt(loop->host->participant(), sa::dds::topics::leader_tdpa(), q);
  sa::dds::Reader<sa_msg_Event> events(loop->host->participant(), sa::dds::topics::event());
  DelayedContact r;
  std::vector<double> z, f;
  for (int i = 0; i < 6000; ++i) {
    loop->run(1);
    sa_msg_PassivityState ps{};
    if (lt.take_latest(ps) > 0) {
      for (int j = 0; j < 7; ++j) r.min_energy = std::min(r.min_energy, ps.energy[j]);
    }
    if (i > 2000) r.force_max = std::max(r.force_max, loop->gt.contact_force_norm);
    if (i >= 4000) {
      z.push_back(loop->lp.position[2]);
      f.push_back(loop->gt.contact_force_norm);
    }
  }
  events.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
    if (std::string(e.kind) == "safety_stop") r.safety_stop = true;
  });
  auto stddev = [](const std::vector<double>& v) {
    double m = 0, s2 = 0;
    for (double x : v) m += x / v.size();
    for (double x : v) s2 += (x - m) * (x - m) / v.size();
    return std::sqrt(s2);
  };
  r.leader_z_std = stddev(z);
  r.force_std = stddev(f);
  return r;
}

TEST(TeleopLoop, TdpaKeepsADelayedStiffContactStable) {
  const DelayedContact on = delayed_contact(true);
  const DelayedContact off = delayed_contact(false);
  std::printf("20 ms round trip, stiff contact:\n"
              "  TDPA on : leader z std %.3f mm, contact force std %.2f N, max %.1f N, min channel energy %.4f J%s\n"
              "  TDPA off: leader z std %.3f mm, contact force std %.2f N, max %.1f N%s\n",
              1e3 * on.leader_z_std, on.force_std, on.force_max, on.min_energy, on.safety_stop ? " SAFETY STOP" : "",
              1e3 * off.leader_z_std, off.force_std, off.force_max, off.safety_stop ? " SAFETY STOP" : "");
  EXPECT_FALSE(on.safety_stop);
  EXPECT_LT(on.leader_z_std, 0.5e-3) << "no sustained oscillation of the leader with TDPA";
  // The observer can dip slightly below zero only while a joint is too slow for damping to
  // act (|dq| < 1e-4 rad/s); it stays bounded.
  EXPECT_GT(on.min_energy, -0.01) << "observed channel energy stays bounded";
  // Without TDPA the same delayed contact chatters: the leader bounces and the contact
  // force peaks far higher (measured 2.5 mm leader z std, 670 N peaks in development).
  EXPECT_GT(off.leader_z_std, 5 * on.leader_z_std);
  EXPECT_GT(off.force_max, 2 * on.force_max);
}

}  // namespace
