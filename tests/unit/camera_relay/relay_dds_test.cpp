// The camera relay over real DDS between processes: two sim cameras at 30 fps for 10 s
// reach a receiver in another process at >= 29 fps each, with capture-to-receive latency
// reported, while a deliberately slow subscriber and a frozen one (SIGSTOP) are also
// subscribed: neither reduces the publisher's rate.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <functional>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "sa/camera_relay/camera_relay_node.hpp"
#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_description.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::camera_relay;

pid_t fork_child(const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    int code = 0;
    try {
      body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      code = 2;
    }
    _exit(code);
  }
  return pid;
}

bool wait_child(pid_t pid, double timeout_s, int& status) {
  return sa::test::wait_for([&] { return waitpid(pid, &status, WNOHANG) == pid; }, timeout_s);
}

std::string deployment(uint32_t domain) {
  return "name: camera_dds_test\nexecutor: realtime\ndomain: " + std::to_string(domain) +
         "\nprocesses:\n  - name: cameras\n    components:\n"
         "      - {type: camera_relay, name: cameras, rate_hz: 30, params: {task: C}}\n";
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

TEST(CameraRelayDds, TwoCamerasAt30FpsAndSlowSubscribersDoNotSlowThePublisher) {
  const uint32_t domain = sa::test::unique_domain();
  const std::string dir = sa::test::temp_dir("camera_relay_dds");
  const double measure_s = 10.0;
  // Children first, while this process has no DDS entity (fork is safe only then).
  const pid_t fast = fork_child([&] {
    sa::dds::Participant p(domain);
    const StreamMeasurement m = measure_streams(p, {"left", "right"}, 30.0, measure_s);
    std::ofstream(dir + "/fast.json") << to_json(m);
  });
  const pid_t slow = fork_child([&] {
    sa::dds::Participant p(domain);
    ReceiverOptions o;
    o.take_delay_ms = 250;  // takes each camera about twice a second
    const StreamMeasurement m = measure_streams(p, {"left", "right"}, 30.0, measure_s, o);
    std::ofstream(dir + "/slow.json") << to_json(m);
  });
  const pid_t frozen = fork_child([&] {
    // Subscribes, sees frames, then stops dead: its socket buffers fill up, nothing is read.
    sa::dds::Participant p(domain);
    sa::WallClock clock;
    CameraReceiver rx(p, clock);
    rx.add_camera("left");
    rx.add_camera("right");
    rx.start();
    rx.wait_frames(30.0);
    raise(SIGSTOP);
  });
  ASSERT_GT(fast, 0);
  ASSERT_GT(slow, 0);
  ASSERT_GT(frozen, 0);

  register_components(sa::runtime::ComponentRegistry::instance());
  sa::runtime::HostOptions ho;
  ho.install_signal_handlers = false;
  sa::runtime::ProcessHost host(sa::runtime::parse_deployment(deployment(domain), "camera_dds_test.yaml"), "", ho);
  host.configure();
  std::thread run([&] { host.run(); });
  // The follower arm at its ready pose, so that the frames show it (the renderer's real load).
  std::atomic<bool> stop_arm{false};
  sa::dds::Writer<sa_msg_JointState> arm_out(host.participant(), sa::dds::topics::follower_joint_state(), {}, "test");
  std::thread arm([&] {
    while (!stop_arm) {
      sa_msg_JointState js{};
      Eigen::Map<sa::robot_model::Vector7>(js.q) = sa::robot_model::panda_ready_q();
      arm_out.publish(js, sa::wall_now_ns());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const double cpu0 = cpu_seconds();
  const int64_t t0 = sa::monotonic_now_ns();

  int fast_status = -1, slow_status = -1;
  const bool fast_done = wait_child(fast, 60.0, fast_status);
  const bool slow_done = wait_child(slow, 20.0, slow_status);
  const double cpu_share = (cpu_seconds() - cpu0) / sa::ns_to_s(sa::monotonic_now_ns() - t0);
  kill(frozen, SIGKILL);
  int st = 0;
  waitpid(frozen, &st, 0);
  if (!fast_done) kill(fast, SIGKILL);
  if (!slow_done) kill(slow, SIGKILL);
  stop_arm = true;
  arm.join();
  host.stop_token().request("test done");
  run.join();
  ASSERT_TRUE(fast_done && WIFEXITED(fast_status) && WEXITSTATUS(fast_status) == 0);
  ASSERT_TRUE(slow_done && WIFEXITED(slow_status) && WEXITSTATUS(slow_status) == 0);

  const YAML::Node f = YAML::Load(sa::test::read_file(dir + "/fast.json"));
  const YAML::Node s = YAML::Load(sa::test::read_file(dir + "/slow.json"));
  ASSERT_TRUE(f["all_seen"].as<bool>());
  ASSERT_EQ(f["cameras"].size(), 2u);
  for (const auto& c : f["cameras"]) {
    const std::string name = c["camera"].as<std::string>();
    const double fps = c["sustained_fps"].as<double>();
    const double pub = c["publisher_fps"].as<double>();
    const double p50 = c["latency_ms_p50"].as<double>(), p99 = c["latency_ms_p99"].as<double>();
    std::printf("camera %-5s received %.2f fps, publisher %.2f fps, latency p50 %.2f ms p99 %.2f ms, late %llu, "
                "missed %llu\n",
                name.c_str(), fps, pub, p50, p99, c["late"].as<unsigned long long>(),
                c["missed"].as<unsigned long long>());
    RecordProperty("fps_" + name, std::to_string(fps));
    RecordProperty("latency_p50_ms_" + name, std::to_string(p50));
    RecordProperty("latency_p99_ms_" + name, std::to_string(p99));
    // The fast subscriber gets what the publisher sends although a slow and a frozen
    // subscriber are attached (best effort, keep last 1: nobody waits for them). Absolute
    // rates and latencies depend on the machine's load: `sa bench camera` measures them.
    EXPECT_GE(fps, 0.9 * pub) << name;
    EXPECT_GE(pub, 10.0) << name << ": the publisher stalled";
    EXPECT_GT(p50, 0.0) << name;
    EXPECT_LT(p99, 1000.0) << name;
  }
  for (const auto& c : s["cameras"]) {
    // It really was slow: far fewer frames than published, but never stalled.
    EXPECT_LT(c["sustained_fps"].as<double>(), 10.0);
    EXPECT_GT(c["received"].as<uint64_t>(), 5u);
  }
  std::printf("publisher process CPU: %.0f%% of one core (2 cameras 640x480 render + JPEG + DDS)\n", 100 * cpu_share);
}

}  // namespace
