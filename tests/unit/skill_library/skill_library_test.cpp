// The skill catalog (validation, plugins) and the runner (two-phase changes, the skill
// clock, parameter hashes).
#include <dlfcn.h>

#include <gtest/gtest.h>

#include <csignal>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "sa/common/error.hpp"
#include "sa/skill_library/builtin_skills.hpp"
#include "sa/skill_library/skill_library.hpp"

namespace {

using namespace sa::skill_library;
constexpr double kPi = std::numbers::pi;
constexpr int64_t kMs = 1'000'000;

// FNV-1a 64 from its definition (offset basis and prime of the FNV specification).
uint64_t fnv1a_reference(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

// With a tip stiffness of 180/pi Nm/rad the wiggle's torque in Nm reads as its angle in deg.
Wrench6 eval(SkillRunner& r, int64_t now_ns) {
  SkillInput in;
  in.dt = 1e-3;
  in.tip_rot_stiffness = {180.0 / kPi, 0.0, 0.0, 180.0 / kPi};
  Wrench6 f{};
  r.evaluate(now_ns, in, f);
  return f;
}

TEST(SkillCatalog, HoldsTheBuiltinsInOrder) {
  SkillCatalog c;
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.names(), "wiggle, spiral_search, push, none");
  for (const auto& d : c.skills()) EXPECT_EQ(d.origin, "built-in");
  EXPECT_EQ(c.index_of("push"), 2);
  EXPECT_EQ(c.find("nosuch"), nullptr);
}

TEST(SkillCatalog, RejectsInvalidDescriptorsWithAReason) {
  SkillCatalog c;
  auto base = [] {
    SkillDescriptor d = Push::descriptor();
    d.name = "my_push";
    return d;
  };
  auto expect_error = [&](SkillDescriptor d, const std::string& needle) {
    try {
      c.add(std::move(d));
      ADD_FAILURE() << "accepted; expected an error containing " << needle;
    } catch (const sa::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SkillDescriptor d = base();
  d.name = "Bad Name";
  expect_error(d, "invalid skill name");
  d = base();
  d.name = "wiggle";
  expect_error(d, "exists already");
  d = base();
  d.params[0].default_value = 100.0;  // force range is [0, 40]
  expect_error(d, "min <= default <= max");
  d = base();
  d.params[1].name = d.params[0].name;
  expect_error(d, "appears twice");
  d = base();
  d.make = nullptr;
  expect_error(d, "no factory");
  d = base();
  d.version = "a-very-long-version-string";
  expect_error(d, "version");
  EXPECT_NO_THROW(c.add(base()));
  EXPECT_EQ(c.index_of("my_push"), 4);
}

TEST(ParamsHash, IsFnv1aOverTheSortedCanonicalList) {
  SkillCatalog c;
  const SkillDescriptor& push = *c.find("push");
  const std::vector<double> v = {10.0, 0.0};
  EXPECT_EQ(canonical_params(push, v), "force=10;ramp_s=0;");
  EXPECT_EQ(params_hash(push, v), fnv1a_reference("force=10;ramp_s=0;"));
  EXPECT_EQ(fnv1a_reference("a"), 0xaf63dc4c8601ec8cull);  // published FNV-1a test vector

  // Sorted by name regardless of declaration order; %.17g round-trips the double.
  const SkillDescriptor& spiral = *c.find("spiral_search");
  std::vector<double> sv;
  for (const auto& p : spiral.params) sv.push_back(p.default_value);
  const std::string canon = canonical_params(spiral, sv);
  EXPECT_EQ(canon.rfind("f_lat_max=10;f_push=8;fade_s=0.10000000000000001;found_depth=0.002;phase0=0;pitch=", 0), 0u)
      << canon;
  EXPECT_NE(canon.find("pitch=0.00050000000000000001;"), std::string::npos) << canon;
  sv[0] = std::nextafter(sv[0], 1.0);  // the smallest change changes the hash
  EXPECT_NE(params_hash(spiral, sv), fnv1a_reference(canon));
}

TEST(SkillRunner, RejectsBadRequestsAndKeepsTheRunningSkill) {
  SkillCatalog c;
  SkillRunner r(c, "wiggle");
  const uint64_t h0 = r.running_hash();
  auto rejected = [&](std::string_view skill, std::vector<ParamAssignment> p, const std::string& needle) {
    const std::string why = r.request(skill, p);
    EXPECT_NE(why.find(needle), std::string::npos) << "reason: '" << why << "'";
    EXPECT_FALSE(r.pending());
    EXPECT_EQ(r.running().name, "wiggle");
    EXPECT_EQ(r.target().name, "wiggle");
    EXPECT_EQ(r.running_hash(), h0);
  };
  rejected("nosuch", {}, "unknown skill 'nosuch' (known: wiggle, spiral_search, push, none)");
  rejected("wiggle", {{"a_q", 1.0}}, "unknown parameter 'a_q' for skill wiggle");
  rejected("", {{"angle_rx", 9.0}}, "angle_rx = 9 is out of range [-1, 5] deg");
  rejected("wiggle", {{"angle_rx", NAN}}, "angle_rx must be finite");
  rejected("spiral_search", {{"r0", 0.01}, {"r_max", 0.005}}, "r0 = 0.01 m must not exceed r_max = 0.005 m");
  // One bad item rejects the whole request, including its good items.
  rejected("wiggle", {{"angle_rx", 1.5}, {"f_rx", -1.0}}, "f_rx = -1 is out of range");
}

TEST(SkillRunner, ChangesAreStagedThenAppliedAndTheClockFollowsActivation) {
  SkillCatalog c;
  SkillRunner r(c, "wiggle");
  const double a = kWiggleMinAngleDeg, f_rx = 1.5;  // defaults (no task: the lower bound)
  EXPECT_EQ(eval(r, 5 * kMs)[kRx], 0.0);  // inactive: zero
  r.set_active(true, 1000 * kMs);         // t = 0 at 1 s
  EXPECT_NEAR(eval(r, 1000 * kMs)[kRx], 0.0, 1e-12);
  EXPECT_NEAR(eval(r, 1100 * kMs)[kRx], a * std::sin(2 * kPi * f_rx * 0.1), 1e-12);

  // A parameter change of the running skill is staged, applied, and keeps the clock.
  ASSERT_EQ(r.request("wiggle", std::vector<ParamAssignment>{{"angle_rx", 1.2}}), "");
  EXPECT_TRUE(r.pending());
  EXPECT_NEAR(eval(r, 1200 * kMs)[kRx], a * std::sin(2 * kPi * f_rx * 0.2), 1e-12);  // still old
  EXPECT_NE(r.target_hash(), r.running_hash());
  const auto applied = r.apply_pending(1201 * kMs);
  EXPECT_TRUE(applied.any);
  EXPECT_FALSE(applied.switched);
  EXPECT_EQ(r.target_hash(), r.running_hash());
  EXPECT_NEAR(eval(r, 1300 * kMs)[kRx], 1.2 * std::sin(2 * kPi * f_rx * 0.3), 1e-12);

  // Switching to another skill while active restarts the clock at the switch tick.
  ASSERT_EQ(r.request("push", std::vector<ParamAssignment>{{"ramp_s", 1.0}}), "");
  r.apply_pending(2000 * kMs);
  EXPECT_EQ(r.running().name, "push");
  EXPECT_NEAR(eval(r, 2500 * kMs)[kZ], 10.0 * 0.5, 1e-12);
  // ... and back: wiggle starts again from t = 0 with its tuned amplitude.
  ASSERT_EQ(r.request("wiggle", {}), "");
  r.apply_pending(3000 * kMs);
  EXPECT_NEAR(eval(r, 3100 * kMs)[kRx], 1.2 * std::sin(2 * kPi * f_rx * 0.1), 1e-12);
  EXPECT_EQ(eval(r, 3100 * kMs)[kZ], 0.0);

  // Deactivation zeroes the output; reactivation restarts the clock.
  r.set_active(false, 4000 * kMs);
  EXPECT_EQ(eval(r, 4000 * kMs)[kRx], 0.0);
  r.set_active(true, 5000 * kMs);
  EXPECT_NEAR(eval(r, 5050 * kMs)[kRx], 1.2 * std::sin(2 * kPi * f_rx * 0.05), 1e-12);
}

TEST(SkillRunner, ConfigureSkillSetsStartingParametersOrThrows) {
  SkillCatalog c;
  SkillRunner r(c, "push");
  r.configure_skill("push", std::vector<ParamAssignment>{{"force", 5.0}}, "t.yaml:3");
  r.set_active(true, 0);
  EXPECT_EQ(eval(r, kMs)[kZ], 5.0);
  EXPECT_THROW(r.configure_skill("push", std::vector<ParamAssignment>{{"force", 99.0}}, "t.yaml:3"), sa::ConfigError);
  EXPECT_THROW(r.configure_skill("nosuch", {}, "t.yaml:3"), sa::ConfigError);
  EXPECT_THROW(SkillRunner(c, "nosuch"), sa::ConfigError);
}

// A skill defined in the test itself, registered in-process like a plugin would.
class NanSkill final : public Skill {
 public:
  void set_params(const ParamView&) noexcept override {}
  void evaluate(const SkillInput&, Wrench6& f) noexcept override { f = {0, 0, 0, NAN, 0, 0}; }
};

TEST(SkillRunner, NonFiniteSkillOutputBecomesZeroAndIsCounted) {
  SkillCatalog c;
  c.add({"nan_skill", "1", "returns NaN", "rx", {}, [] { return std::make_unique<NanSkill>(); }});
  SkillRunner r(c, "nan_skill");
  r.set_active(true, 0);
  for (double v : eval(r, kMs)) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(r.invalid_outputs(), 1u);
}

TEST(Plugins, LoadFromTheSearchPathAndRun) {
  SkillCatalog c;
  const auto scan = c.load_plugins({SA_TEST_PLUGIN_DIR, "/nonexistent/dir"});
  EXPECT_TRUE(scan.errors.empty()) << scan.errors.front();
  ASSERT_EQ(scan.loaded, std::vector<std::string>{"test_square"});
  const SkillDescriptor* d = c.find("test_square");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->version, "0.1.0");
  EXPECT_NE(d->origin.find("libsa_skill_test_square.so"), std::string::npos);
  ASSERT_EQ(d->params.size(), 3u);
  EXPECT_EQ(d->params[0].name, "a");
  // Loading the same library again adds nothing.
  EXPECT_TRUE(c.load_plugins({SA_TEST_PLUGIN_DIR}).loaded.empty());
  EXPECT_EQ(c.size(), 5u);

  SkillRunner r(c, "test_square");
  ASSERT_EQ(r.request("", std::vector<ParamAssignment>{{"a", 0.8}, {"offset_ry", 0.3}}), "");
  r.apply_pending(0);
  r.set_active(true, 0);
  // Square wave at 2 Hz: positive in the first quarter second, negative in the second.
  EXPECT_EQ(eval(r, 100 * kMs)[kRx], 0.8);
  EXPECT_EQ(eval(r, 300 * kMs)[kRx], -0.8);
  EXPECT_EQ(eval(r, 300 * kMs)[kRy], 0.3);
  // The plugin's own check() reaches the caller as the reason.
  EXPECT_EQ(r.request("", std::vector<ParamAssignment>{{"offset_ry", 1.0}}), "offset_ry must not exceed a");
}

TEST(Plugins, SelectingAnUnknownNameLoadsItsLibraryOnDemand) {
  SkillCatalog c;
  SkillRunner r(c, "wiggle", {"/nonexistent", SA_TEST_PLUGIN_DIR});
  EXPECT_EQ(c.find("test_square"), nullptr);
  ASSERT_EQ(r.request("test_square", {}), "");
  r.apply_pending(0);
  EXPECT_EQ(r.running().name, "test_square");
  const std::string why = r.request("other", {});
  EXPECT_NE(why.find("no libsa_skill_other.so on the skill path '/nonexistent:" SA_TEST_PLUGIN_DIR "'"),
            std::string::npos)
      << why;
}

TEST(Plugins, BrokenLibrariesAreRefusedWithAReason) {
  SkillCatalog c;
  const auto scan = c.load_plugins({SA_TEST_BROKEN_PLUGIN_DIR});
  EXPECT_TRUE(scan.loaded.empty());
  ASSERT_EQ(scan.errors.size(), 2u);
  // Sorted by file name: bad_abi, then no_entry.
  EXPECT_NE(scan.errors[0].find("built against skill ABI 999"), std::string::npos) << scan.errors[0];
  EXPECT_NE(scan.errors[1].find("missing sa_skill_plugin_abi()"), std::string::npos) << scan.errors[1];
  EXPECT_EQ(c.size(), 4u);
  EXPECT_THROW(c.load_plugin("/nonexistent/libsa_skill_x.so"), sa::ConfigError);
}

// True if the dynamic loader has `path` mapped in this process (RTLD_NOLOAD loads nothing).
bool loaded_here(const std::string& path) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (h) dlclose(h);
  return h != nullptr;
}

TEST(Plugins, TheCheckReportsAPluginsSkillsWithoutLoadingItHere) {
  const auto r = SkillCatalog::check_plugin(SA_TEST_PLUGIN_DIR "/libsa_skill_test_square.so");
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.skills.size(), 1u);
  EXPECT_EQ(r.skills[0].name, "test_square");
  EXPECT_EQ(r.skills[0].version, "0.1.0");
  EXPECT_NE(r.skills[0].origin.find("libsa_skill_test_square.so"), std::string::npos);
  ASSERT_EQ(r.skills[0].params.size(), 3u);
  EXPECT_EQ(r.skills[0].params[0].name, "a");
  EXPECT_FALSE(r.skills[0].make);  // a description only: nothing of the plugin runs in this process
}

TEST(Plugins, APluginThatCrashesInRegistrationOrConstructionIsReportedNotSuffered) {
  const std::string reg = SA_TEST_CRASHING_PLUGIN_DIR "/libsa_skill_crash_register.so";
  const std::string ctor = SA_TEST_CRASHING_PLUGIN_DIR "/libsa_skill_crash_constructor.so";
  const auto r = SkillCatalog::check_plugin(reg);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("crashed while loading or registering its skills (signal " + std::to_string(SIGSEGV)),
            std::string::npos)
      << r.error;
  const auto c = SkillCatalog::check_plugin(ctor);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.error.find("(signal " + std::to_string(SIGABRT)), std::string::npos) << c.error;

  // The library scan reports both and goes on: this process is alive, the good plugin loads.
  SkillCatalog cat;
  const auto scan = cat.load_plugins({SA_TEST_CRASHING_PLUGIN_DIR, SA_TEST_PLUGIN_DIR});
  ASSERT_EQ(scan.errors.size(), 2u);
  EXPECT_NE(scan.errors[0].find("libsa_skill_crash_constructor.so: crashed"), std::string::npos) << scan.errors[0];
  EXPECT_NE(scan.errors[1].find("libsa_skill_crash_register.so: crashed"), std::string::npos) << scan.errors[1];
  EXPECT_EQ(scan.loaded, std::vector<std::string>{"test_square"});
  EXPECT_THROW(cat.load_plugin(reg), sa::ConfigError);
  EXPECT_FALSE(loaded_here(reg));
  EXPECT_FALSE(loaded_here(ctor));
}

TEST(Plugins, SearchPathAppendsSaSkillPath) {
  ::setenv("SA_SKILL_PATH", "/a::/b", 1);
  EXPECT_EQ(skill_search_path({"/c", ""}), (std::vector<std::string>{"/c", "/a", "/b"}));
  ::unsetenv("SA_SKILL_PATH");
  EXPECT_EQ(skill_search_path({}), std::vector<std::string>{});
}

}  // namespace
