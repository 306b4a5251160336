// Two hosts in two network namespaces run deployment/sim_two_host.yaml, one
// `sa launch --host` each: a bilateral and a shared trial. Samples cross the veth pair
// both ways, the follower tracks the leader, feedback arrives at the leader host, the
// trial completes (the trial monitor on the follower host stops both launchers), and the
// leader<->follower round trip measured by the pre-flight pings is reported.
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "two_host_support.hpp"

namespace {

using namespace sa;
using two_host_test::HostLauncher;
using two_host_test::Recorder;

constexpr double kTrialS = 6.0;

// Largest joint error |q_f - q_l| between each follower sample and the leader sample
// sent just before it (the setpoint it tracked), over the samples after `from_ns`, split
// by the feedback torque at that moment: below `free_nm` (moving, light touch) the joint
// impedance must track; above it the contact holds the follower back by design (the
// error is tau / K, and in contact the follower bounds its setpoint's lead).
struct TrackingErrors {
  std::vector<double> free, contact;
};
TrackingErrors tracking_errors(const Recorder& r, int64_t from_ns, double free_nm) {
  TrackingErrors out;
  size_t j = 0, k = 0;
  bool caught_up = false;
  for (const auto& f : r.follower_js) {
    const int64_t t = f.sample.header.stamp_ns;
    if (t < from_ns) continue;
    while (j + 1 < r.leader_js.size() && r.leader_js[j + 1].sample.header.stamp_ns <= t) ++j;
    if (j >= r.leader_js.size() || r.leader_js[j].sample.header.stamp_ns > t) continue;
    while (k + 1 < r.feedback.size() && r.feedback[k + 1].sample.header.stamp_ns <= t) ++k;
    double fb = 0;
    if (k < r.feedback.size()) {
      for (double tau : r.feedback[k].sample.tau) fb = std::max(fb, std::abs(tau));
    }
    double e = 0;
    for (int i = 0; i < 7; ++i) e = std::max(e, std::abs(f.sample.q[i] - r.leader_js[j].sample.q[i]));
    // From the moment the follower has caught up with the leader (it rejoins a moving
    // leader at catch_up_speed, 0.5 rad/s: on a loaded machine that takes past the first
    // second).
    caught_up = caught_up || e < 0.01;
    if (!caught_up) continue;
    (fb < free_nm ? out.free : out.contact).push_back(e);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// `security`: a directory from `sa security init` (both hosts use it), or "" for plain DDS.
void run_trial(const preflight::NetnsPair& pair, const std::string& method, uint32_t domain,
               const std::string& security = {}) {
  SCOPED_TRACE(method + (security.empty() ? "" : " secured"));
  const std::string dir = test::temp_dir("two-host-" + method);
  const std::string result = dir + "/trial.json";
  auto spec = runtime::load_deployment(two_host_test::deployment_path());
  spec.domain = domain;
  const std::string args = two_host_test::deployment_path() + " --set method=" + method + " --set time_limit_s=" +
                           std::to_string(static_cast<int>(kTrialS)) + " --set result_file=" + result +
                           " --status-interval 2 --peer-timeout 30" +
                           (security.empty() ? std::string() : " --security " + security);

  // The observer sits on the leader host, as the operator's tools would.
  two_host_test::NetnsEnter enter(pair.name(0));
  ASSERT_TRUE(enter.ok());
  dds::DomainConfig observer = runtime::host_domain_config(spec, "leader");
  if (!security.empty()) observer.security = dds::load_identity(security, "inspector");
  dds::Participant participant(observer);
  Recorder rec(participant);

  HostLauncher follower(pair.name(1), args + " --host follower", dir + "/follower.log", domain);
  HostLauncher leader(pair.name(0), args + " --host leader", dir + "/leader.log", domain);
  const int rl = leader.wait_exit(60);
  const int rf = follower.wait_exit(20);
  const std::string ol = leader.output(), of = follower.output();
  EXPECT_EQ(rl, 0) << ol;
  EXPECT_EQ(rf, 0) << of;
  EXPECT_NE(ol.find("shutdown requested (reason=trial_end)"), std::string::npos) << ol;
  EXPECT_NE(of.find("shutdown requested (reason=trial_end)"), std::string::npos) << of;

  // The trial completed (success or the time limit), judged on the follower host.
  const std::string json = test::read_file(result);
  ASSERT_NE(json.find("\"t_entire_s\""), std::string::npos) << json << "\n" << of;
  testing::Test::RecordProperty(method + "_result", json);

  // Pre-flight across the hosts: same file, and the two namespaces share one clock, so
  // the true offset is 0 and the estimate must be within its own error bound.
  EXPECT_NE(ol.find("pre-flight PASS same deployment"), std::string::npos) << ol;
  if (!security.empty()) {
    EXPECT_NE(ol.find("pre-flight PASS same CA"), std::string::npos) << ol;
    EXPECT_NE(of.find("pre-flight PASS security"), std::string::npos) << of;
  }
  const auto clock = two_host_test::parse_clock_line(ol, "follower");
  ASSERT_TRUE(clock.found) << ol;
  EXPECT_LE(std::abs(clock.offset_ms), clock.bound_ms + 0.002) << ol;
  std::printf("[%s] leader<->follower DDS round trip (pre-flight pings): min %.0f us, median %.0f us; clock offset "
              "%+.3f ms (+-%.3f)\n",
              method.c_str(), clock.rtt_min_us, clock.rtt_median_us, clock.offset_ms, clock.bound_ms);
  std::fflush(stdout);  // before the next fork (Background) copies the buffer
  testing::Test::RecordProperty(method + "_rtt_median_us", std::to_string(clock.rtt_median_us));

  std::lock_guard lock(rec.mutex);
  // Samples cross both ways: the follower's joint state and feedback reach the leader
  // host at (most of) 1 kHz ...
  ASSERT_FALSE(rec.follower_js.empty());
  const double span_s = 1e-9 * static_cast<double>(rec.follower_js.back().sample.header.stamp_ns -
                                                    rec.follower_js.front().sample.header.stamp_ns);
  // The trial may end early (a success, or a judged failure on an overloaded machine):
  // the stream must cover the trial as the follower host judged it, and a few seconds.
  const double sim_s = nlohmann::json::parse(json).at("sim_time_s").get<double>();
  EXPECT_GT(sim_s, 2.0) << json;
  EXPECT_GT(span_s, 0.8 * sim_s) << json;
  EXPECT_GT(static_cast<double>(rec.follower_js.size()), 0.5 * 1000 * span_s);
  EXPECT_GT(static_cast<double>(rec.feedback.size()), 0.5 * 1000 * span_s);
  double max_fb = 0;
  for (const auto& f : rec.feedback) {
    for (double t : f.sample.tau) max_fb = std::max(max_fb, std::abs(t));
  }
  EXPECT_GT(max_fb, 0.01) << "feedback torque carries the follower's interaction";
  // ... and the leader's reaches the follower host: follower_control tracked it.
  const auto& seen = rec.details_seen["follower_control"];
  EXPECT_TRUE(std::any_of(seen.begin(), seen.end(), [](const std::string& d) { return d.rfind("tracking", 0) == 0; }))
      << "follower_control never tracked the leader";
  EXPECT_TRUE(rec.details_seen["leader_control"].count("feedback ok"));
  // The follower tracks: joint impedance K >= 50 Nm/rad against interaction torques of a
  // few Nm gives errors of a few 0.01 rad at most once it has caught up with the leader
  // (the first second: catch-up from the start pose at 0.5 rad/s). Harder contact is
  // reported, not bounded: there the error is the contact's, not the link's.
  constexpr double kFreeNm = 3.0;
  const auto errs = tracking_errors(rec, rec.follower_js.front().sample.header.stamp_ns + kNsPerSec, kFreeNm);
  ASSERT_GT(errs.free.size(), 500u);
  const double p50 = quantile(errs.free, 0.5), p95 = quantile(errs.free, 0.95);
  std::printf("[%s] tracking |q_f - q_l|max over joints, feedback < %.0f Nm: p50 %.4f rad, p95 %.4f rad (%zu samples); "
              "in harder contact: p95 %.4f rad (%zu samples); max feedback %.2f Nm\n",
              method.c_str(), kFreeNm, p50, p95, errs.free.size(), quantile(errs.contact, 0.95), errs.contact.size(),
              max_fb);
  std::fflush(stdout);  // before the next fork (Background) copies the buffer
  EXPECT_LT(p50, 0.02);
  // The tail is the link's as long as the follower tracked throughout: a follower that went
  // stale (no leader sample within 20 ms: a starved 2-core machine running the secured 1 kHz
  // loop beside other tests) or stopped on a speed reflex holds where it is while the leader
  // moves on, and those holds are reported, not bounded.
  const auto& fc_counters = rec.counters["follower_control"];
  auto counter = [&](const char* k) {
    const auto it = fc_counters.find(k);
    return it == fc_counters.end() ? int64_t{0} : it->second;
  };
  const int64_t holds = counter("stale_events") + counter("velocity_stops") + counter("ee_speed_stops");
  std::printf("[%s] follower holds: %lld stale, %lld velocity stops, %lld EE speed stops (%zu counters seen)\n",
              method.c_str(), static_cast<long long>(counter("stale_events")),
              static_cast<long long>(counter("velocity_stops")), static_cast<long long>(counter("ee_speed_stops")),
              fc_counters.size());
  std::fflush(stdout);  // before the next fork copies the buffer
  if (holds == 0) {
    EXPECT_LT(p95, 0.05);
  }
  const auto fc = rec.status.find("follower_control");
  ASSERT_NE(fc, rec.status.end());
  EXPECT_EQ(fc->second.host, "follower");
}

TEST(TwoHostTrial, BilateralAndSharedTrialsAcrossTwoNamespaces) {
  SA_REQUIRE_NETNS();
  preflight::NetnsPair pair("sah");
  // The bilateral trial runs secured: both hosts with credentials from one `sa security init`.
  const std::string sec = test::temp_dir("two-host-sec") + "/sec";
  const auto init = test::run_command(test::sa_bin() + " security init " + two_host_test::deployment_path() +
                                          " --out " + sec,
                                      120);
  ASSERT_EQ(init.exit_code, 0) << init.output;
  run_trial(pair, "bilateral", test::unique_domain(), sec);
  run_trial(pair, "shared", test::unique_domain());
}

}  // namespace
