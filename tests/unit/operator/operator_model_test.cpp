// The operator's stages against a scripted scene (no physics): the leader goes where the
// hand pulls it (a light first-order lag), the peg is where the leader is unless a surface
// or a scripted bore floor stops it, and the eye sees the peg exactly at the camera rate
// (no bias, no noise, no delay) so that what is checked is the strategy, not perception.
#include "sa/operator/operator_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace {

using namespace sa::operator_model;
constexpr double kDt = 0.001;

Participant expert() {
  Participant p = sample_participant(Level::expert, 0, 1);
  p.orientation_error_rad = 0.0;  // no drifting tilt: the scene has no rotations
  p.tremor_amplitude_m = 0.0;
  return p;
}

struct Scene {
  Eigen::Vector3d grip{-0.02, 0.01, 0.04};  // leader EE in H
  double floor_z = 0.0;                      // the peg stops here (the surface, or the bore's jam)
  // Optional: a bore of radius `bore_r` at the hole (0: the floor is everywhere), the eye's
  // bias, and a rotation about the tool axis that can be seen (a part that is not round).
  double bore_r = 0.0, bore_floor = -0.01;
  Eigen::Vector3d seen_bias = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  bool part_has_yaw = false;
  double floor_at(const Eigen::Vector3d& p) const {
    return bore_r > 0 && p.head<2>().norm() < bore_r ? bore_floor : floor_z;
  }
  Eigen::Vector3d peg() const { return Eigen::Vector3d(grip.x(), grip.y(), std::max(grip.z(), floor_at(grip))); }
};

Eigen::Isometry3d grip_pose(const Scene& scene) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = scene.grip;
  T.linear() = (Eigen::AngleAxisd(scene.yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

// Runs the model until `until(out)` or `t_end`; returns the samples of hand target and peg.
struct Sample {
  double t;
  Activity activity;
  Eigen::Vector3d hand, peg, grip;
  double speed;
  OperatorOutput out;
};
template <class F, class G>
std::vector<Sample> run(OperatorModel& m, Scene& scene, bool feels, double t_end, F&& script, G&& until) {
  std::vector<Sample> out;
  OperatorOutput o;
  Eigen::Vector3d last = scene.grip;
  Percept seen;
  const Participant& p = m.participant();
  for (int i = 0; i * kDt < t_end; ++i) {
    const double t = i * kDt;
    script(t, scene);
    OperatorInput in;
    in.t = t;
    in.H_T_L = grip_pose(scene);
    in.v_L.head<3>() = (scene.grip - last) / kDt;
    if (i % 33 == 0) {  // a camera frame (30 fps)
      seen.valid = true;
      seen.offset_H = scene.peg() + scene.seen_bias;
      seen.yaw = scene.part_has_yaw ? scene.yaw : 0.0;
      seen.captured_at = t;
    }
    in.seen = seen;
    m.step(in, kDt, o);
    last = scene.grip;
    // The leader follows the hand target (a stiff grip on a light arm: 20 ms lag); with
    // force feedback the contact is rendered, so the leader stops where the peg stops. The
    // grip turns toward where the hand's torque about the tool axis holds it.
    scene.grip += (o.hand_target_H - scene.grip) * (kDt / 0.02);
    scene.yaw += o.wrench_H[5] / p.hand_rot_stiffness * (kDt / 0.02);
    if (scene.bore_r > 0 && scene.grip.z() < 0 && scene.grip.head<2>().norm() > scene.bore_r) {
      scene.grip.head<2>() *= scene.bore_r / scene.grip.head<2>().norm();  // the bore's wall
    }
    if (feels) scene.grip.z() = std::max(scene.grip.z(), scene.floor_at(scene.grip));
    out.push_back({t, o.activity, o.hand_target_H, scene.peg(), scene.grip, in.v_L.head<3>().norm(), o});
    if (until(o)) break;
  }
  return out;
}

OperatorModel started(const Participant& p, uint64_t seed, const Scene& scene, double corner_radius = 0.02) {
  OperatorModel m(p, seed, corner_radius);
  m.reset(grip_pose(scene));
  return m;
}

// Runs from the start until the press begins, then with the floor at `floor(s)` (s: seconds
// since the press began) until `stop(o, s)`; `pressed_at` receives when the press began.
template <class Floor, class Stop>
std::vector<Sample> run_pressing(OperatorModel& m, Scene& scene, bool feels, double t_end, double& pressed_at,
                                 Floor&& floor, Stop&& stop) {
  pressed_at = -1;
  double now = 0;
  return run(
      m, scene, feels, t_end,
      [&](double t, Scene& sc) {
        now = t;
        sc.floor_z = pressed_at < 0 ? 0.0 : floor(t - pressed_at);
      },
      [&](const OperatorOutput& o) {
        if (o.activity == Activity::press && pressed_at < 0) pressed_at = now;
        return pressed_at > 0 && stop(o, now - pressed_at);
      });
}

TEST(OperatorModel, ReachesInOneSmoothMoveHoversStillAndDescendsSlowlyNearContact) {
  Scene scene;
  OperatorModel m = started(expert(), 7, scene);
  const auto s = run(m, scene, true, 20.0, [](double, Scene&) {}, [](const OperatorOutput& o) {
    return o.activity == Activity::press;
  });
  ASSERT_EQ(s.back().activity, Activity::press) << "contact reached and felt";
  // The reach: a bell-shaped speed profile (minimum jerk): one peak, in the middle third.
  size_t end_reach = 0;
  while (end_reach < s.size() && s[end_reach].activity == Activity::approach) ++end_reach;
  double peak = 0;
  size_t at = 0;
  for (size_t i = 0; i < end_reach; ++i) {
    if (s[i].speed > peak) {
      peak = s[i].speed;
      at = i;
    }
  }
  const double t_peak = s[at].t;
  double t_move_end = 0;  // first time the speed falls below 5 % of the peak after it
  for (size_t i = at; i < end_reach; ++i) {
    if (s[i].speed < 0.05 * peak) {
      t_move_end = s[i].t;
      break;
    }
  }
  std::printf("reach: peak %.1f mm/s at %.2f s, ends %.2f s; descent starts %.2f s\n", 1e3 * peak, t_peak, t_move_end,
              s[end_reach].t);
  EXPECT_GT(t_peak, 0.3 * t_move_end);
  EXPECT_LT(t_peak, 0.7 * t_move_end);
  EXPECT_LE(peak, 1.2 * expert().move_speed) << "no faster than the level's speed";
  // Lined up before descending: within a pixel (0.58 mm) laterally.
  EXPECT_LT(s[end_reach].peg.head<2>().norm(), 0.6e-3);
  // The last 2 mm above the surface at the slow final speed.
  double v_final = 0;
  for (const auto& x : s) {
    if (x.activity == Activity::descend && x.peg.z() < 2e-3 && x.peg.z() > 0.5e-3) v_final = std::max(v_final, x.speed);
  }
  EXPECT_LT(v_final, 0.0045) << "near contact people descend at 2-5 mm/s";
}

TEST(OperatorModel, WithoutFeelThePressAimFollowsTheSeenPegDown) {
  const Participant p = expert();
  Scene scene;
  OperatorModel m = started(p, 11, scene);
  // Once pressed, the peg goes in at 2 mm/s (the floor under it recedes from the mouth).
  double pressed_at = -1;
  const auto s = run_pressing(
      m, scene, false, 25.0, pressed_at, [](double since) { return -0.002 * since; },
      [](const OperatorOutput&, double since) { return since > 8.0; });
  ASSERT_GT(pressed_at, 0.0) << "contact seen";
  // The aim stays a margin below the seen peg (unilateral_press_m at the intended force),
  // however deep the peg has gone: 16 mm after 8 s.
  const double margin = p.unilateral_press_m;
  int checked = 0;
  for (const auto& x : s) {
    if (x.t < pressed_at + 2.0 || x.activity != Activity::press) continue;
    EXPECT_NEAR(x.peg.z() - x.hand.z(), margin, 0.5 * margin) << "t " << x.t;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  EXPECT_LT(s.back().peg.z(), -0.012) << "the peg went in with the aim";
}

// One model for every method: the same person in a scene that renders the contact
// (bilateral, shared) and in one that does not (unilateral) is the same hand until the
// contact makes the scenes differ; then only what the hand feels decides that it presses
// by feel in one and by sight in the other.
TEST(OperatorModel, TheMethodReachesTheModelOnlyThroughWhatTheHandFeels) {
  Scene rendered, free;
  OperatorModel a = started(expert(), 3, rendered);
  OperatorModel b = started(expert(), 3, free);
  auto never = [](const OperatorOutput&) { return false; };
  const auto sa = run(a, rendered, true, 15.0, [](double, Scene&) {}, never);
  const auto sb = run(b, free, false, 15.0, [](double, Scene&) {}, never);
  ASSERT_EQ(sa.size(), sb.size());
  size_t differ = 0;
  while (differ < sa.size() && sa[differ].grip == sb[differ].grip) {
    ASSERT_EQ(sa[differ].out.wrench_H, sb[differ].out.wrench_H) << "t " << sa[differ].t;
    ASSERT_EQ(sa[differ].activity, sb[differ].activity);
    ++differ;
  }
  ASSERT_LT(differ, sa.size()) << "the contact made the scenes differ";
  EXPECT_GT(sa[differ].t, 2.0) << "not before the reach and descent";
  EXPECT_LT(sa[differ].peg.z(), 1e-4) << "they differ where the peg meets the surface";
  EXPECT_TRUE(sa.back().out.presses_by_feel) << "contact rendered: pressing by feel";
  EXPECT_FALSE(sb.back().out.presses_by_feel) << "nothing rendered: pressing by sight";
}

// The reflex: a felt push well above the intended one (here the leader is thrown 40 mm up by
// what it renders) eases the push off one reflex latency later (50-100 ms), not before.
TEST(OperatorModel, AFeltSpikeIsEasedOffOneReflexLatencyLater) {
  const Participant p = expert();
  Scene scene;
  OperatorModel m = started(p, 5, scene);
  double pressed_at = -1, now = 0, spike_at = -1;
  const auto s = run(
      m, scene, true, 20.0,
      [&](double t, Scene& sc) {
        now = t;
        if (pressed_at > 0 && t > pressed_at + 0.6 && spike_at < 0) {
          spike_at = t;
          sc.floor_z = 0.04;
        }
      },
      [&](const OperatorOutput& o) {
        if (o.activity == Activity::press && pressed_at < 0) pressed_at = now;
        return spike_at > 0 && now > spike_at + 0.3;
      });
  ASSERT_GT(spike_at, 0.0);
  auto push_at = [&](double t) {
    for (const auto& x : s) {
      if (x.t >= t) return -x.out.felt_force_H.z();
    }
    return 0.0;
  };
  const double intended = p.push_force_n;
  EXPECT_GT(push_at(spike_at + p.reflex_latency_s - 0.01), 2.0 * intended) << "no reaction before the latency";
  EXPECT_LT(push_at(spike_at + p.reflex_latency_s + 0.03), 1.6 * intended) << "eased off after it";
  EXPECT_GT(m.reflexes(), 0);
  for (const auto& x : s) {
    EXPECT_LE(x.out.felt_force_H.norm(), p.max_hand_force_n + 1e-9);
  }
}

// Stall detection: a peg blocked in the bore makes the person react within their patience
// (plus the depth filter's lag); one that keeps going in slowly does not.
TEST(OperatorModel, AStallIsDetectedOnABlockedPegNotOnSlowProgress) {
  const Participant p = expert();
  for (const double rate : {0.0, 0.0008}) {
    Scene scene;
    OperatorModel m = started(p, 9, scene);
    double pressed_at = -1;
    // In the bore at once: 2 mm down, then in at `rate` m/s.
    const auto s = run_pressing(
        m, scene, true, 30.0, pressed_at, [&](double since) { return -0.002 - rate * since; },
        [](const OperatorOutput& o, double since) { return o.activity != Activity::press || since > 8.0; });
    ASSERT_GT(pressed_at, 0.0);
    if (rate == 0.0) {
      double stopped = -1;  // the peg at the bore's floor
      for (const auto& x : s) {
        if (stopped < 0 && x.peg.z() < -0.002 + 1e-6) stopped = x.t;
      }
      ASSERT_GT(stopped, 0.0);
      EXPECT_NE(s.back().activity, Activity::press) << "blocked: a reaction";
      // The patience, after the view's delay and the depth filter's settling to within the
      // progress step (0.3 mm of a 2 mm step: about two 0.3 s time constants).
      EXPECT_LT(s.back().t - stopped, p.patience_s + p.reaction_delay_s + 0.7);
      EXPECT_GT(s.back().t - stopped, p.patience_s);
    } else {
      EXPECT_EQ(s.back().activity, Activity::press) << "slow progress (0.8 mm/s) is progress";
    }
  }
}

// Finding the hole: a biased eye lines the peg up 0.5 mm beside a bore that captures within
// 0.3 mm; the light-contact spiral around the believed centre (out to 2.5 sd of the level's
// bias) reaches it, the grip's drop is felt as a catch, and the peg goes in from there.
TEST(OperatorModel, TheSearchFindsAHoleBesideTheBelievedCentreAndRelocalises) {
  Participant p = expert();
  p.lateral_bias_m = 0.3e-3;  // 2.5 sd = 0.75 mm
  Scene scene;
  scene.bore_r = 0.3e-3;
  scene.seen_bias = Eigen::Vector3d(0.5e-3, 0.0, 0.0);  // centred in view = 0.5 mm off the hole
  OperatorModel m = started(p, 13, scene);
  std::vector<Activity> seq;
  const auto s = run(m, scene, true, 40.0, [](double, Scene&) {}, [&](const OperatorOutput& o) {
    if (seq.empty() || seq.back() != o.activity) seq.push_back(o.activity);
    return scene.peg().z() < -0.005;
  });
  ASSERT_LT(s.back().peg.z(), -0.005) << "the peg went in";
  EXPECT_NE(std::find(seq.begin(), seq.end(), Activity::search), seq.end()) << "after searching";
  // The spiral stays around the believed centre (where the peg is seen centred, 0.5 mm beside
  // the hole), within its radius plus the bore's capture.
  for (const auto& x : s) {
    if (x.activity == Activity::search) {
      EXPECT_LT((x.peg.head<2>() + scene.seen_bias.head<2>()).norm(), 0.9e-3);
    }
  }
}

// Tilt and slide, the second search: the peg is tilted toward the believed centre (its edge
// there the low one), slid across it, and straightened.
TEST(OperatorModel, TheSecondSearchTiltsAndSlidesThenStraightens) {
  Participant p = expert();
  Scene scene;  // no bore: nothing to find
  OperatorModel m = started(p, 17, scene);
  std::vector<Activity> seq;
  double max_tilt_torque = 0;
  const auto s = run(m, scene, true, 40.0, [](double, Scene&) {}, [&](const OperatorOutput& o) {
    if (seq.empty() || seq.back() != o.activity) seq.push_back(o.activity);
    if (o.activity == Activity::slide) max_tilt_torque = std::max(max_tilt_torque, o.wrench_H.segment<2>(3).norm());
    return seq.size() > 1 && seq[seq.size() - 2] == Activity::slide;
  });
  ASSERT_GE(seq.size(), 2u);
  const auto search = std::find(seq.begin(), seq.end(), Activity::search);
  const auto slide = std::find(seq.begin(), seq.end(), Activity::slide);
  ASSERT_NE(slide, seq.end()) << "a tilt and slide";
  EXPECT_LT(search, slide) << "after a spiral";
  // The grip here does not tilt, so the hand's torque shows the tilt it holds: the wrist's
  // stiffness times about 3 deg, and none once straightened.
  EXPECT_NEAR(max_tilt_torque, p.hand_rot_stiffness * 0.05, 0.2 * p.hand_rot_stiffness * 0.05);
  EXPECT_LT(s.back().out.wrench_H.segment<2>(3).norm(), 0.1 * p.hand_rot_stiffness * 0.05);
}

// Yaw: a rectangular peg seen turned 5 deg from the hole is turned back before the descent,
// to within two pixels' motion of its corners.
TEST(OperatorModel, ARotationAboutTheToolAxisIsSeenAndTurnedOut) {
  const double corner = 0.0215;  // task D: 35 x 25 mm
  const double deadband = 0.58e-3 / corner;
  Scene scene;
  scene.part_has_yaw = true;
  scene.yaw = 5.0 * std::numbers::pi / 180.0;
  OperatorModel m = started(expert(), 19, scene, corner);
  const auto s = run(m, scene, true, 20.0, [](double, Scene&) {}, [](const OperatorOutput& o) {
    return o.activity == Activity::descend;
  });
  ASSERT_EQ(s.back().activity, Activity::descend);
  EXPECT_LT(std::abs(scene.yaw), 2.0 * deadband) << scene.yaw * 180 / std::numbers::pi << " deg";
}

}  // namespace
