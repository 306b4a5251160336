#include "sa/skill_library/skill_library_node.hpp"

#include <algorithm>
#include <iterator>
#include <array>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/skill_library/builtin_skills.hpp"
#include "sa/skill_library/skill_library.hpp"

namespace sa::skill_library {
namespace {

constexpr size_t kMaxParams = 64;
constexpr size_t kMaxSkills = 64;

std::string_view bounded(const char* s, size_t cap) { return {s, strnlen(s, cap)}; }

class SkillLibraryNode final : public runtime::Component {
 public:
  ~SkillLibraryNode() override = default;

  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    const std::string initial = p.get_string("skill", kDefaultSkill);
    always_active_ = p.get_string("activation", "eta", {"eta", "always"}) == "always";
    search_path_ = skill_search_path(p.get_strings("plugin_paths", {}));
    const std::vector<std::string> required = p.get_strings("plugins", {});
    max_force_ = p.get("max_force_n", kMaxSkillForceN, 0.0, 500.0);
    max_torque_ = p.get("max_torque_nm", kMaxSkillTorqueNm, 0.0, 100.0);

    const auto scan = catalog_.load_plugins(search_path_);
    for (const auto& e : scan.errors) {
      ctx.log().warn("{}", e);
      plugin_errors_.push_back(e);
    }
    for (const auto& name : required) {
      if (catalog_.find(name)) continue;
      const std::string why = catalog_.load_by_name(name, search_path_);
      if (!why.empty()) throw ConfigError(p.where("plugins") + ": " + p.source() + ": plugin '" + name + "': " + why);
    }
    if (!catalog_.find(initial)) {
      const std::string why = catalog_.load_by_name(initial, search_path_);
      if (!why.empty()) throw ConfigError(p.where("skill") + ": " + p.source() + ": parameter 'skill': " + why);
    }
    if (catalog_.size() > kMaxSkills) {
      throw ConfigError(p.source() + ": more than " + std::to_string(kMaxSkills) + " skills in the library");
    }
    runner_ = std::make_unique<SkillRunner>(catalog_, initial, search_path_);

    // skills: {wiggle: {a_rx: 1.2}, spiral_search: {pitch: 0.001}}: starting parameters.
    const YAML::Node skills = p.raw("skills");
    if (skills) {
      if (!skills.IsMap()) throw ConfigError(p.where("skills") + ": " + p.source() + ": 'skills' must be a map");
      for (const auto& entry : skills) {
        const std::string name = entry.first.as<std::string>();
        const std::string where = yaml_location(entry.first, p.file().empty() ? p.source() : p.file());
        if (!entry.second.IsMap()) throw ConfigError(where + ": skills." + name + " must be a map of parameter: value");
        std::vector<std::string> keys;
        std::vector<double> values;
        for (const auto& kv : entry.second) {
          keys.push_back(kv.first.as<std::string>());
          try {
            values.push_back(kv.second.as<double>());
          } catch (const YAML::Exception&) {
            throw ConfigError(yaml_location(kv.second, p.file()) + ": skills." + name + "." + keys.back() +
                              " is not a number");
          }
        }
        std::vector<ParamAssignment> a;
        for (size_t i = 0; i < keys.size(); ++i) a.push_back({keys[i], values[i]});
        runner_->configure_skill(name, a, where + ": " + p.source());
      }
    }

    period_ns_ = static_cast<int64_t>(std::llround(1e9 / ctx.rate_hz()));
    eta_in_ = ctx.reader(dds::topics::autonomy_level());
    contact_in_ = ctx.reader(dds::topics::contact_state());
    pose_in_ = ctx.reader(dds::topics::follower_ee_pose());
    task_in_ = ctx.reader(dds::topics::task());
    command_in_ = ctx.reader(dds::topics::skill_command());
    wrench_out_ = ctx.writer(dds::topics::skill_wrench());
    status_out_ = ctx.writer(dds::topics::skill_status());
    events_ = runtime::EventWriter(ctx);

    // Status buffers owned here (_release = false): publishing allocates nothing.
    status_.params._buffer = status_params_.data();
    status_.params._maximum = kMaxParams;
    status_.params._release = false;
    status_.available._buffer = status_available_.data();
    status_.available._maximum = kMaxSkills;
    status_.available._release = false;
    assignments_.reserve(kMaxParams);

    ctx.log().info("skill {} (activation {}), library: {}{}", initial, always_active_ ? "always" : "eta > 0",
                   catalog_.names(), search_path_.empty() ? "" : " (plugin path " + join(search_path_) + ")");
  }

  void activate() override {
    const int64_t now = ctx_->clock().now_ns();
    publish_status(now);
    for (const auto& e : plugin_errors_) events_.publish("plugin_error", e.c_str(), 0.0, now);
    eta_ = 0.0;
    runner_->set_active(always_active_, now);
  }

  void deactivate() override { runner_->set_active(false, ctx_->clock().now_ns()); }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::skill; }

  void step(const runtime::TickInfo& t) noexcept override {
    const int64_t now = t.now_ns;
    // A change staged in the previous tick runs from this one.
    const SkillRunner::Applied applied = runner_->apply_pending(now);
    if (applied.switched) ++switches_;

    bool staged = false;
    command_in_.take_each([&](const sa_msg_SkillCommand& c, const dds_sample_info_t&) {
      staged = handle_command(c, now) || staged;
    });
    // The status says what runs from the next tick on (the allocator attributes by stamp).
    if (staged) publish_status(now + period_ns_);

    sa_msg_AutonomyLevel level{};
    if (eta_in_.take_latest(level) > 0 && std::isfinite(level.eta)) eta_ = level.eta;
    sa_msg_ContactState cs{};
    if (contact_in_.take_latest(cs) > 0) {
      input_.contact.valid = true;
      input_.contact.phase = static_cast<ContactPhase>(std::clamp(static_cast<int>(cs.phase), 0, 5));
      input_.contact.lateral_force = cs.lateral_force;
      input_.contact.axial_force = cs.axial_force;
      input_.contact.depth = cs.depth;
      input_.contact.lateral_offset = cs.lateral_offset;
      input_.contact.near_hole = cs.near_hole;
    }

    read_arm_and_task();

    const bool was_active = runner_->active();
    runner_->set_active(always_active_ || eta_ > 0.0, now);
    if (runner_->active() && !was_active) ++activations_;
    input_.dt = t.dt_s;
    input_.eta = eta_;
    Wrench6 f{};
    runner_->evaluate(now, input_, f);
    for (int j = 0; j < 6; ++j) {
      const double lim = j < 3 ? max_force_ : max_torque_;
      if (std::fabs(f[j]) > lim) {
        f[j] = std::copysign(lim, f[j]);
        ++clamped_;
      }
    }
    sa_msg_Wrench w{};
    for (int j = 0; j < 3; ++j) {
      w.force[j] = f[j];
      w.torque[j] = f[3 + j];
    }
    wrench_out_.publish(w, now);
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("commands_accepted", static_cast<int64_t>(accepted_));
    r.counter("commands_rejected", static_cast<int64_t>(rejected_));
    r.counter("switches", static_cast<int64_t>(switches_));
    r.counter("activations", static_cast<int64_t>(activations_));
    r.counter("clamped", static_cast<int64_t>(clamped_));
    r.counter("invalid_outputs", static_cast<int64_t>(runner_->invalid_outputs()));
    r.counter("plugin_errors", static_cast<int64_t>(plugin_errors_.size()));
    // Ticks without the follower's tip stiffness (sa/follower/ee_pose): angle skills idle.
    r.counter("no_tip_stiffness", static_cast<int64_t>(no_stiffness_));
    char d[128];
    std::snprintf(d, sizeof(d), "%s %s %s", runner_->running().name.c_str(), runner_->running().version.c_str(),
                  runner_->active() ? "active" : "idle");
    r.detail(d);
  }

 private:
  // The tip's rotational stiffness (follower ee_pose) and the task (sa/task): what a skill
  // that works in angles or from the geometry needs.
  void read_arm_and_task() noexcept {
    sa_msg_EePose pose{};
    if (pose_in_.take_latest(pose) > 0) {
      bool finite = true;
      for (double k : pose.tip_rot_stiffness) finite = finite && std::isfinite(k);
      if (finite) std::copy(std::begin(pose.tip_rot_stiffness), std::end(pose.tip_rot_stiffness),
                            input_.tip_rot_stiffness.begin());
    }
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0 && std::isfinite(task.clearance) && std::isfinite(task.friction) &&
        std::isfinite(task.peg_size[0]) && std::isfinite(task.peg_size[1])) {
      input_.task.valid = true;
      input_.task.clearance = task.clearance;
      // The width the peg rocks across: the diameter, the short side, across flats.
      input_.task.peg_size = task.shape == sa_msg_SHAPE_RECTANGLE ? std::min(task.peg_size[0], task.peg_size[1])
                             : task.shape == sa_msg_SHAPE_HEXAGON ? std::sqrt(3.0) * task.peg_size[0]
                                                                  : task.peg_size[0];
      input_.task.friction = task.friction;
      input_.task.symmetry = static_cast<int>(task.symmetry);
    }
    if (input_.tip_rot_stiffness == std::array<double, 4>{}) ++no_stiffness_;
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ":") + x;
    return s;
  }

  // Validates and stages one command; publishes skill_switch or skill_rejected. True if staged.
  bool handle_command(const sa_msg_SkillCommand& c, int64_t now) noexcept {
    const std::string_view skill = bounded(c.skill, sizeof(c.skill));
    assignments_.clear();
    std::string why;
    if (c.params._length > kMaxParams || (c.params._length > 0 && c.params._buffer == nullptr)) {
      why = "too many parameters (at most 64)";
    } else {
      for (uint32_t i = 0; i < c.params._length; ++i) {
        const sa_msg_Parameter& prm = c.params._buffer[i];
        assignments_.push_back({bounded(prm.key, sizeof(prm.key)), prm.value});
      }
      why = runner_->request(skill, assignments_);
    }
    char detail[512];
    if (!why.empty()) {
      ++rejected_;
      std::snprintf(detail, sizeof(detail), "request_id=%" PRIu64 " skill=%.*s running=%s reason=%s", c.request_id,
                    static_cast<int>(skill.size()), skill.data(), runner_->running().name.c_str(), why.c_str());
      events_.publish("skill_rejected", detail, 0.0, now);
      return false;
    }
    ++accepted_;
    const SkillDescriptor& d = runner_->target();
    const bool switches = &d != &runner_->running();
    int n = std::snprintf(detail, sizeof(detail),
                          "request_id=%" PRIu64 " skill=%s version=%s params_hash=%016" PRIx64
                          " switched=%d effective_ns=%" PRId64 " set=",
                          c.request_id, d.name.c_str(), d.version.c_str(), runner_->target_hash(), switches ? 1 : 0,
                          now + period_ns_);
    for (const auto& a : assignments_) {
      if (n < 0 || static_cast<size_t>(n) >= sizeof(detail)) break;
      n += std::snprintf(detail + n, sizeof(detail) - static_cast<size_t>(n), "%s%.*s:%.17g",
                         &a == assignments_.data() ? "" : ",", static_cast<int>(a.key.size()), a.key.data(), a.value);
    }
    events_.publish("skill_switch", detail, switches ? 1.0 : 0.0, now + period_ns_);
    return true;
  }

  void publish_status(int64_t stamp) noexcept {
    const SkillDescriptor& d = runner_->target();
    copy_string(status_.skill, d.name);
    copy_string(status_.version, d.version);
    status_.params_hash = runner_->target_hash();
    const auto values = runner_->target_values();
    const size_t np = std::min(d.params.size(), kMaxParams);
    for (size_t i = 0; i < np; ++i) {
      copy_string(status_params_[i].key, d.params[i].name);
      status_params_[i].value = values[i];
    }
    status_.params._length = static_cast<uint32_t>(np);
    const size_t ns = std::min(catalog_.size(), kMaxSkills);
    for (size_t i = 0; i < ns; ++i) copy_string(status_available_[i], catalog_.at(i).name);
    status_.available._length = static_cast<uint32_t>(ns);
    status_out_.publish(status_, stamp);
  }

  runtime::ComponentContext* ctx_ = nullptr;
  SkillCatalog catalog_;
  std::unique_ptr<SkillRunner> runner_;
  std::vector<std::string> search_path_;
  std::vector<std::string> plugin_errors_;
  bool always_active_ = false;
  double max_force_ = kMaxSkillForceN, max_torque_ = kMaxSkillTorqueNm;
  int64_t period_ns_ = 1'000'000;
  double eta_ = 0.0;
  SkillInput input_;
  std::vector<ParamAssignment> assignments_;
  dds::Reader<sa_msg_AutonomyLevel> eta_in_;
  dds::Reader<sa_msg_ContactState> contact_in_;
  dds::Reader<sa_msg_SkillCommand> command_in_;
  dds::Reader<sa_msg_EePose> pose_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Writer<sa_msg_Wrench> wrench_out_;
  dds::Writer<sa_msg_SkillStatus> status_out_;
  runtime::EventWriter events_;
  sa_msg_SkillStatus status_{};
  std::array<sa_msg_Parameter, kMaxParams> status_params_{};
  std::array<char[32], kMaxSkills> status_available_{};
  uint64_t accepted_ = 0, rejected_ = 0, switches_ = 0, activations_ = 0, clamped_ = 0, no_stiffness_ = 0;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"skill_library", "skill library: wiggle, spiral_search, push, none and plugins; f_ff in the EE frame",
         [] { return std::make_unique<SkillLibraryNode>(); }});
}

}  // namespace sa::skill_library
