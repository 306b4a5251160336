// The launcher's supervision on one host: depends_on order, restart per policy after a
// crash, a hung process (no status heartbeat) killed and restarted, `never` honoured,
// a clean stop of everything on SIGTERM; and the single-host pre-flight output.
#include <signal.h>

#include <fstream>
#include <map>
#include <mutex>

#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/test/support.hpp"

#include <gtest/gtest.h>

namespace {

using namespace sa;

const char* kDeployment = R"(name: supervision
executor: realtime
processes:
  - name: base
    restart: on-failure
    restart_backoff_s: 0.2
    heartbeat_timeout_s: 2
    components: [{type: skill_library, rate_hz: 100}]
  - name: dependent
    depends_on: [base]
    restart: on-failure
    restart_backoff_s: 0.2
    heartbeat_timeout_s: 2
    components: [{type: autonomy_allocator, rate_hz: 100}]
  - name: oneshot
    restart: never
    components: [{type: state_understanding, rate_hz: 100}]
)";

struct Seen {
  int pid = 0;
  std::string state;
};

class StatusWatch {
 public:
  explicit StatusWatch(uint32_t domain)
      : participant_(dds::default_domain_config(domain)), reader_(participant_, dds::topics::status()) {}
  Seen get(const std::string& component) {
    reader_.take_each([&](const sa_msg_ComponentStatus& s, const dds_sample_info_t&) {
      static const char* names[] = {"UNCONFIGURED", "INACTIVE", "ACTIVE", "FINALIZED", "ERROR"};
      latest_[s.component] = Seen{s.pid, names[static_cast<int>(s.state)]};
    });
    return latest_[component];
  }
  bool wait_active(const std::string& component, int not_pid, double timeout_s, int* pid = nullptr) {
    return test::wait_for(
        [&] {
          const Seen s = get(component);
          if (s.state == "ACTIVE" && s.pid != 0 && s.pid != not_pid) {
            if (pid) *pid = s.pid;
            return true;
          }
          return false;
        },
        timeout_s);
  }

 private:
  dds::Participant participant_;
  dds::Reader<sa_msg_ComponentStatus> reader_;
  std::map<std::string, Seen> latest_;
};

bool alive(int pid) { return kill(pid, 0) == 0; }

TEST(Supervision, RestartsPerPolicyKillsHungProcessesAndStopsCleanly) {
  const std::string dir = test::temp_dir("supervision");
  const std::string file = dir + "/supervision.yaml";
  std::ofstream(file) << kDeployment;
  const uint32_t domain = test::unique_domain();
  const std::string log = dir + "/launch.log";
  // exec: the Background pid is the launcher itself, so SIGTERM reaches only it.
  test::Background launcher("exec env SA_DOMAIN=" + std::to_string(domain) + " " + test::sa_bin() + " launch " + file +
                                " --status-interval 1 2>&1",
                            log);
  StatusWatch watch(domain);
  int base = 0, dependent = 0, oneshot = 0;
  ASSERT_TRUE(watch.wait_active("skill_library", 0, 20, &base)) << test::read_file(log);
  ASSERT_TRUE(watch.wait_active("autonomy_allocator", 0, 20, &dependent)) << test::read_file(log);
  ASSERT_TRUE(watch.wait_active("state_understanding", 0, 20, &oneshot)) << test::read_file(log);
  {
    const std::string out = test::read_file(log);
    const auto b = out.find("started process 'base'"), d = out.find("started process 'dependent'");
    ASSERT_NE(b, std::string::npos);
    ASSERT_NE(d, std::string::npos);
    EXPECT_LT(b, d) << "depends_on: dependent starts after base";
  }

  // A hung process (SIGSTOP: alive, but no heartbeat) is killed after heartbeat_timeout_s
  // and restarted under a new pid.
  const int64_t t_stop = monotonic_now_ns();
  ASSERT_EQ(kill(dependent, SIGSTOP), 0);
  int dependent2 = 0;
  ASSERT_TRUE(watch.wait_active("autonomy_allocator", dependent, 20, &dependent2)) << test::read_file(log);
  const double hung_s = ns_to_s(monotonic_now_ns() - t_stop);
  EXPECT_GE(hung_s, 2.0) << "not before the heartbeat timeout";
  EXPECT_FALSE(alive(dependent));
  EXPECT_NE(test::read_file(log).find("published no status heartbeat"), std::string::npos);

  // A crash is restarted (on-failure) ...
  ASSERT_EQ(kill(base, SIGKILL), 0);
  int base2 = 0;
  ASSERT_TRUE(watch.wait_active("skill_library", base, 20, &base2)) << test::read_file(log);
  EXPECT_NE(test::read_file(log).find("process 'base' killed by signal"), std::string::npos);

  // ... but not with restart: never; the table says so.
  ASSERT_EQ(kill(oneshot, SIGKILL), 0);
  ASSERT_TRUE(test::wait_for([&] { return test::read_file(log).find("! process oneshot: FAILED") != std::string::npos; },
                             10))
      << test::read_file(log);
  EXPECT_NE(watch.get("state_understanding").pid, 0);  // last seen: the killed one
  EXPECT_FALSE(alive(oneshot));

  // SIGTERM to the launcher: every process stopped, exit code 1 (a process failed).
  ASSERT_EQ(kill(launcher.pid(), SIGTERM), 0);
  ASSERT_TRUE(test::wait_for([&] { return !launcher.running(); }, 15)) << test::read_file(log);
  EXPECT_EQ(launcher.stop(SIGTERM, 0), 1) << test::read_file(log);
  EXPECT_FALSE(alive(base2));
  EXPECT_FALSE(alive(dependent2));
  kill(dependent, SIGKILL);  // in case it survived (already asserted)
}

TEST(Supervision, SingleHostCheckPrintsEveryItemWithAVerdict) {
  const std::string dir = test::temp_dir("supervision");
  const std::string file = dir + "/supervision.yaml";
  std::ofstream(file) << kDeployment;
  const auto r = test::run_command("SA_DOMAIN=" + std::to_string(test::unique_domain()) + " " + test::sa_bin() +
                                       " launch " + file + " --check",
                                   60, false);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* item : {"deployment", "network", "dds config", "real-time", "cpu governor", "qos"}) {
    EXPECT_NE(r.output.find(std::string(item) + " "), std::string::npos) << item << "\n" << r.output;
  }
  EXPECT_NE(r.output.find("PASS  qos"), std::string::npos) << r.output;
  const auto x = test::run_command(test::sa_bin() + " launch " + file + " --print-dds-config", 30, false);
  EXPECT_EQ(x.exit_code, 0);
  EXPECT_NE(x.output.find("<NetworkInterface name=\"lo\"/>"), std::string::npos) << x.output;
}

}  // namespace
