// The trial graph composed as the two PCs run it (deployment/sim_trial.yaml: a leader
// process, a follower process, the rest) and split into one process per component give
// the same lockstep trial: the layout decides processes and threads, not the tick order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "sa/catalog/catalog.hpp"
#include "sa/common/paths.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/study/trial_runner.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::runtime;

DeploymentSpec load(const std::string& result_file, const std::string& seed) {
  return load_deployment(sa::project_path("deployment/sim_trial.yaml"),
                         {{"executor", "lockstep"}, {"result_file", result_file}, {"seed", seed},
                          {"operator", "intermediate"}, {"time_limit_s", "20"}});
}

// One process per component, in the order the file listed them before it was composed.
DeploymentSpec split(DeploymentSpec d) {
  std::map<std::string, ComponentSpec> by_type;
  for (const auto& p : d.processes) {
    for (const auto& c : p.components) by_type[c.type] = c;
  }
  std::vector<ProcessSpec> out;
  for (const char* type : {"follower_sim", "leader_sim", "operator", "leader_control", "follower_control",
                           "state_understanding", "autonomy_allocator", "skill_library", "trial_monitor"}) {
    EXPECT_EQ(by_type.count(type), 1u) << type;
    ProcessSpec p;
    p.name = type;
    p.components = {by_type[type]};
    out.push_back(p);
  }
  d.processes = out;
  return d;
}

sa::study::TrialResult run(const DeploymentSpec& d, const std::string& result_file) {
  HostOptions o;
  o.install_signal_handlers = false;
  o.domain = sa::dds::DomainConfig{sa::test::unique_domain(), true, {}, {}};
  o.duration_s = 25.0;
  {
    ProcessHost host(d, "", o);
    host.configure();
    host.run();
  }
  std::ifstream in(result_file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::remove(result_file.c_str());
  return sa::study::parse_trial_json(ss.str());
}

TEST(LayoutEquivalence, ComposedAndSeparateProcessesGiveTheSameTrial) {
  sa::catalog::register_all_components();
  const std::string dir = sa::test::temp_dir("layout");
  for (const std::string seed : {"3", "8"}) {
    const std::string file = dir + "/result.json";
    const DeploymentSpec composed = load(file, seed);
    ASSERT_NE(composed.find_process("leader"), nullptr);
    ASSERT_EQ(composed.find_process("follower")->components.size(), 5u) << "the follower PC's loop in one process";
    const auto a = run(composed, file);
    const auto b = run(split(composed), file);
    ASSERT_GT(a.sim_time_s, 1.0) << a.json;
    EXPECT_EQ(a.success, b.success) << a.json << "\n" << b.json;
    EXPECT_EQ(a.failure_reason, b.failure_reason);
    EXPECT_NEAR(a.sim_time_s, b.sim_time_s, 1e-9);
    EXPECT_NEAR(a.t_entire_s, b.t_entire_s, 1e-9);
    EXPECT_NEAR(a.t_insert_s, b.t_insert_s, 1e-9);
    EXPECT_NEAR(a.final_depth_mm, b.final_depth_mm, 1e-6);
    EXPECT_NEAR(a.max_contact_force_n, b.max_contact_force_n, 1e-6);
    EXPECT_EQ(a.jam_count, b.jam_count);
    EXPECT_NEAR(a.eta_active_s, b.eta_active_s, 1e-9);
  }
}

}  // namespace
