// The real-time set-up: the status reports what the process and its loop thread got
// (checked against what the thread observes itself), and a deployment that requires it
// fails with one clear line when it is not permitted.
#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <map>
#include <thread>

#include "sa/common/error.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/executor.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::runtime;

// What the loop thread sees of itself in its first step.
struct Observed {
  std::atomic<bool> done{false};
  int policy = -1, priority = -1;
  uint64_t cpu_mask = 0;
};

class SelfCheck final : public Component {
 public:
  explicit SelfCheck(Observed& o) : o_(o) {}
  void configure(ComponentContext&, sa::Params&) override {}
  void step(const TickInfo&) noexcept override {
    if (o_.done.load()) return;
    sched_param sp{};
    pthread_getschedparam(pthread_self(), &o_.policy, &sp);
    o_.priority = sp.sched_priority;
    cpu_set_t set;
    CPU_ZERO(&set);
    sched_getaffinity(0, sizeof(set), &set);
    for (int c = 0; c < 64; ++c) {
      if (CPU_ISSET(c, &set)) o_.cpu_mask |= uint64_t{1} << c;
    }
    o_.done.store(true);
  }

 private:
  Observed& o_;
};

int64_t vm_locked_kib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::stoll(line.substr(6));
  }
  return -1;
}

// Runs one SelfCheck component for duration_s under `o`; returns its runner's last status
// counters (empty if none was seen).
std::map<std::string, int64_t> run_probe(const RealtimeOptions& o, double duration_s, Observed& seen,
                                         std::vector<RealtimeSetup>* setups = nullptr, uint64_t* ticks = nullptr,
                                         sa_msg_ComponentStatus* status_out = nullptr) {
  sa::dds::Participant p(sa::dds::DomainConfig{sa::test::unique_domain(), true, {}, {}});
  sa::dds::Reader<sa_msg_ComponentStatus> status(p, sa::dds::topics::status());
  sa::WallClock clock;
  StopToken stop;
  ContextInfo info;
  info.name = "rt_probe";
  info.type = "rt_probe";
  info.rate_hz = 1000.0;
  ComponentRunner runner(std::make_unique<SelfCheck>(seen), info, sa::Params(), p, clock, stop);
  runner.configure();
  runner.activate();
  RealtimeExecutor exec(stop, o);
  exec.add(runner);
  std::thread timer([&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(duration_s));
    stop.request("done");
  });
  try {
    exec.run();
  } catch (...) {
    timer.join();
    throw;
  }
  timer.join();
  runner.deactivate();  // publishes a final status
  if (setups) *setups = exec.setups();
  if (ticks) *ticks = runner.ticks();
  std::map<std::string, int64_t> counters;
  sa::test::wait_for(
      [&] {
        status.take_each([&](const sa_msg_ComponentStatus& s, const dds_sample_info_t&) {
          if (std::string_view(s.component) != "rt_probe") return;
          counters.clear();
          for (uint32_t i = 0; i < s.counters._length; ++i) counters[s.counters._buffer[i].name] = s.counters._buffer[i].value;
          if (status_out) {
            status_out->ticks = s.ticks;
            status_out->overruns = s.overruns;
            status_out->deadline_misses = s.deadline_misses;
          }
        });
        return !counters.empty();
      },
      5.0);
  return counters;
}

TEST(RealtimeSetup, StatusReportsWhatTheLoopGot) {
  const bool fifo_permitted = probe_realtime_capabilities().fifo_permitted;
  RealtimeOptions o;
  o.fifo_priority = 10;
  o.cpus = {0};
  o.lock_memory = true;
  Observed seen;
  sa_msg_ComponentStatus last{};
  std::vector<RealtimeSetup> setups;
  const auto c = run_probe(o, 0.3, seen, &setups, nullptr, &last);
  ASSERT_TRUE(seen.done.load());
  ASSERT_FALSE(c.empty()) << "no status sample";
  ASSERT_EQ(setups.size(), 1u);
  // The counters say what the thread itself observes.
  EXPECT_EQ(c.at("rt_fifo_priority"), seen.policy == SCHED_FIFO ? seen.priority : 0);
  EXPECT_EQ(c.at("rt_cpu_mask"), static_cast<int64_t>(seen.cpu_mask));
  EXPECT_EQ(seen.cpu_mask, 1u) << "pinned to CPU 0";
  const int64_t locked = vm_locked_kib();
  EXPECT_EQ(c.at("rt_memory_locked"), locked > 0 ? 1 : 0);
  if (c.at("rt_memory_locked") == 1) {
    // The heap prefault alone is 32 MiB of locked memory.
    EXPECT_GE(c.at("rt_locked_kib"), static_cast<int64_t>(kPrefaultHeapBytes / 1024));
  }
  if (fifo_permitted) {
    EXPECT_EQ(seen.policy, SCHED_FIFO);
    EXPECT_EQ(c.at("rt_fifo_priority"), 10);
    EXPECT_TRUE(setups[0].refused.empty()) << setups[0].summary();
  } else {
    EXPECT_FALSE(setups[0].refused.empty()) << "a refusal is reported, not hidden";
  }
  // The budget (default 0.1 %) and what was used of it, per million ticks.
  EXPECT_EQ(c.at("dl_budget_ppm"), 1000);
  ASSERT_GT(last.ticks, 0u);
  EXPECT_EQ(c.at("dl_used_ppm"), static_cast<int64_t>((last.overruns + last.deadline_misses) * 1'000'000 / last.ticks));
}

// Takes away what the set-up needs (as for a user without rtprio and memlock limits).
void drop_realtime_privileges() {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2] = {};
  syscall(SYS_capget, &hdr, data);
  for (int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    data[cap / 32].effective &= ~(1u << (cap % 32));
    data[cap / 32].permitted &= ~(1u << (cap % 32));
  }
  syscall(SYS_capset, &hdr, data);
  const rlimit zero{0, 0};
  setrlimit(RLIMIT_RTPRIO, &zero);
  setrlimit(RLIMIT_MEMLOCK, &zero);
}

// Exit codes of the child: 3 refused before any step (with the message on stderr), 0 ran
// without the set-up and reported both refusals, other: wrong.
int child(bool required) {
  drop_realtime_privileges();
  RealtimeOptions o;
  o.fifo_priority = 10;
  o.lock_memory = true;
  o.required = required;
  Observed seen;
  std::vector<RealtimeSetup> setups;
  uint64_t ticks = 0;
  try {
    const auto c = run_probe(o, 0.2, seen, &setups, &ticks);
    std::fprintf(stderr, "ran: %s\n", setups.at(0).summary().c_str());
    const bool ok = !setups[0].fifo && !setups[0].memory_locked && setups[0].refused.size() == 2 && ticks > 0 &&
                    c.at("rt_fifo_priority") == 0 && c.at("rt_memory_locked") == 0;
    return ok ? 0 : 5;
  } catch (const sa::RuntimeError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return seen.done.load() ? 4 : 3;
  }
}

TEST(RealtimeSetupDeathTest, RequiredButNotPermittedFailsClearly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(child(true)), testing::ExitedWithCode(3),
              "real-time set-up required \\(realtime: required: true\\) but mlockall not permitted \\([^)]*\\); "
              "SCHED_FIFO priority 10 not permitted \\([^)]*\\): run as root, or grant CAP_SYS_NICE");
}

TEST(RealtimeSetupDeathTest, NotRequiredRunsWithoutAndSaysSo) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(child(false)), testing::ExitedWithCode(0),
              "ran: memory not locked, default scheduler[^;]*; mlockall not permitted .*; SCHED_FIFO priority 10 not "
              "permitted");
}

TEST(RealtimeSetup, DeploymentKeysReachTheProcesses) {
  const DeploymentSpec d = parse_deployment(
      "name: t\nrealtime: {priority: 70, cpus: [0], lock_memory: true, required: true, deadline_miss_budget: 0.002}\n"
      "processes:\n  - name: follower\n    cpus: [1]\n    components: [{type: x}]\n"
      "  - name: logger\n    realtime: false\n    components: [{type: y}]\n"
      "  - name: operator\n    realtime: false\n    priority: 60\n    components: [{type: z}]\n",
      "t.yaml");
  const RealtimeOptions f = realtime_options(d, *d.find_process("follower"));
  EXPECT_EQ(f.fifo_priority, 70);
  EXPECT_EQ(f.cpus, std::vector<int>{1});
  EXPECT_TRUE(f.lock_memory);
  EXPECT_TRUE(f.required);
  EXPECT_DOUBLE_EQ(f.deadline_miss_budget, 0.002);
  const RealtimeOptions l = realtime_options(d, *d.find_process("logger"));
  EXPECT_EQ(l.fifo_priority, 0);
  EXPECT_TRUE(l.cpus.empty());
  EXPECT_FALSE(l.lock_memory);
  EXPECT_FALSE(l.required) << "a non-real-time process asks for nothing, so nothing can be refused";
  const RealtimeOptions op = realtime_options(d, *d.find_process("operator"));
  EXPECT_EQ(op.fifo_priority, 60) << "its own priority, below the real-time loops";
  EXPECT_FALSE(op.lock_memory);
  EXPECT_FALSE(op.required);
  EXPECT_THROW(parse_deployment("name: t\nrealtime: {deadline_miss_budget: 2}\nprocesses: [{name: p, components: "
                                "[{type: x}]}]\n",
                                "t.yaml"),
               sa::ConfigError);
}

}  // namespace
