#pragma once
// The skill library core (DDS-free): a catalog of skill types (built-ins and plugins)
// and a runner that holds the selected skill, its parameters and its clock.
//
// Run-time changes are two-phase. request() validates a selection/parameter change
// against the staged ("target") state and, if valid, stages it; the running skill is
// untouched. apply_pending() makes the staged state the running one; the node calls it
// at the start of the next tick, so a change received in tick k runs from tick k+1 and
// the status announcing it can be published in tick k, stamped with tick k+1's time
// (see docs/shared_autonomy.md, "exact skill attribution").
//
// Time: t = now - t_activate, where t_activate is the tick at which the skill became
// active (set_active(true) after inactivity) or at which a different skill was switched
// in while active. A parameter change of the running skill keeps t (no reset).
//
// Parameter hash: FNV-1a 64 over the canonical list "name=value;" sorted by name, values
// printed with %.17g (canonical_params()).
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sa/skill_library/skill.hpp"

namespace sa::skill_library {

// Validated skill types by name. Pointers/references to descriptors stay valid when
// more skills are added (deque storage).
class SkillCatalog final : public SkillSink {
 public:
  // `with_builtins`: add wiggle, spiral_search, push and none.
  explicit SkillCatalog(bool with_builtins = true);

  // Validates (name, version, parameter specs, make) and adds; throws sa::ConfigError
  // naming the problem. A name already present is an error.
  void add(SkillDescriptor descriptor) override;

  const SkillDescriptor* find(std::string_view name) const;
  int index_of(std::string_view name) const;  // -1 if absent
  const SkillDescriptor& at(size_t i) const { return skills_[i]; }
  size_t size() const { return skills_.size(); }
  const std::deque<SkillDescriptor>& skills() const { return skills_; }
  std::string names() const;  // "wiggle, spiral_search, ..."

  // Loads one plugin library (dlopen) and adds its skills; returns their names. The
  // library is first loaded in a child process (check_plugin()); only if it loads,
  // registers valid skills and makes them there without crashing is it loaded here.
  // Throws sa::ConfigError (crashed in the check, cannot load, missing entry points, ABI
  // mismatch, invalid or duplicate skill). A library loaded before is not loaded again
  // (returns {}).
  std::vector<std::string> load_plugin(const std::string& path);

  struct PluginCheck {
    bool ok = false;
    std::string error;                    // why not: the load error, or the signal it crashed with
    std::vector<SkillDescriptor> skills;  // what it registers (no `make`: nothing of it runs here)
  };
  // Loads `path` in a forked child process: dlopen (its constructors run there), the ABI
  // check, registration, validation, and one make() per skill. A crash (signal), a
  // non-zero exit or no answer within `timeout_s` (then the child is killed) is reported,
  // never suffered. The calling process does not load the library.
  static PluginCheck check_plugin(const std::string& path, double timeout_s = 10.0);

  struct ScanResult {
    std::vector<std::string> loaded;  // skill names added
    std::vector<std::string> errors;  // "path: why" per library that failed
  };
  // Loads every libsa_skill_*.so in `dirs` (missing directories are skipped).
  ScanResult load_plugins(const std::vector<std::string>& dirs);
  // Looks for libsa_skill_<name>.so in `dirs` and loads it. Empty string on success
  // (the skill `name` is then in the catalog), else why not.
  std::string load_by_name(std::string_view name, const std::vector<std::string>& dirs);

 private:
  // load_plugin() without the child-process check (the check itself runs this).
  std::vector<std::string> load_checked_plugin(const std::string& canonical, const std::string& path);
  // The check's child: load, register, make; the verdict as one JSON document on `fd`.
  [[noreturn]] static void check_in_child(const std::string& path, int fd);

  std::deque<SkillDescriptor> skills_;
  std::vector<std::string> loaded_paths_;
  std::string current_origin_ = "built-in";
};

// The plugin search path: `configured` directories first, then the entries of
// $SA_SKILL_PATH (colon-separated), empty entries dropped.
std::vector<std::string> skill_search_path(const std::vector<std::string>& configured);

// "a=1;b=0.5;" sorted by name, %.17g values.
std::string canonical_params(const SkillDescriptor& d, std::span<const double> values);
uint64_t params_hash(const SkillDescriptor& d, std::span<const double> values);

struct ParamAssignment {
  std::string_view key;
  double value = 0.0;
};

class SkillRunner {
 public:
  // Instantiates every skill of the catalog with its defaults and selects `initial`.
  // `search_path`: where request() looks for plugins of unknown skill names.
  // Throws sa::ConfigError for an unknown initial skill.
  SkillRunner(SkillCatalog& catalog, std::string_view initial = "wiggle", std::vector<std::string> search_path = {});

  // Configuration time: sets parameters of `skill` (selected or not) directly, running
  // and staged. Throws sa::ConfigError with `where` and the reason.
  void configure_skill(std::string_view skill, std::span<const ParamAssignment> params, const std::string& where);

  // Run time: validates a change against the staged state; empty `skill` means the
  // staged skill. On success stages it and returns "" (the running skill keeps running
  // until apply_pending()); else returns why and stages nothing. Unknown names are
  // looked up as plugins on the search path (a checked load: a fork, then one dlopen here;
  // outside the 1 kHz budget).
  // Not noexcept-critical: rare, may allocate; never throws.
  std::string request(std::string_view skill, std::span<const ParamAssignment> params) noexcept;

  struct Applied {
    bool any = false;       // something was pending
    bool switched = false;  // a different skill runs now
  };
  // Makes the staged state the running one. noexcept, allocation-free. `now_ns`: the
  // tick's time (the new skill's time origin if it switched while active).
  Applied apply_pending(int64_t now_ns) noexcept;
  bool pending() const noexcept { return pending_; }

  // Activation (e.g. eta > 0): a rising edge resets the running skill and sets t = 0.
  void set_active(bool active, int64_t now_ns) noexcept;
  bool active() const noexcept { return active_; }

  // f_ff of the running skill at now_ns (zero while inactive). Non-finite output from a
  // skill is replaced by zero and counted. noexcept, allocation-free.
  void evaluate(int64_t now_ns, SkillInput& in, Wrench6& f_ff) noexcept;
  double time_since_activation(int64_t now_ns) const noexcept;

  // The running skill.
  const SkillDescriptor& running() const { return catalog_.at(running_); }
  std::span<const double> running_values() const { return states_[running_].values; }
  uint64_t running_hash() const noexcept { return states_[running_].hash; }
  // The staged skill (what the status reports; equals running() when nothing is pending).
  const SkillDescriptor& target() const { return catalog_.at(target_); }
  std::span<const double> target_values() const { return states_[target_].target; }
  uint64_t target_hash() const noexcept { return states_[target_].target_hash; }

  const SkillCatalog& catalog() const { return catalog_; }
  uint64_t invalid_outputs() const noexcept { return invalid_outputs_; }

 private:
  struct State {
    std::unique_ptr<Skill> skill;
    std::vector<double> values;  // running parameters
    std::vector<double> target;  // staged parameters
    uint64_t hash = 0, target_hash = 0;
    bool dirty = false;          // target differs from values
  };
  void ensure_states();
  // Validates `params` on top of `base` for skill i; fills `out`. Empty string if valid.
  std::string merge(size_t i, std::span<const ParamAssignment> params, std::vector<double>& out) const;

  SkillCatalog& catalog_;
  std::vector<std::string> search_path_;
  std::vector<State> states_;
  size_t running_ = 0, target_ = 0;
  bool pending_ = false;
  bool active_ = false;
  int64_t t0_ns_ = 0;
  uint64_t invalid_outputs_ = 0;
  std::vector<double> scratch_;
};

}  // namespace sa::skill_library
