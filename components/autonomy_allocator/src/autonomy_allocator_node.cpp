#include "sa/autonomy_allocator/autonomy_allocator_node.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "sa/autonomy_allocator/autonomy_allocator.hpp"
#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/node_io.hpp"

namespace sa::autonomy_allocator {
namespace {

struct SkillTag {
  bool valid = false;
  int64_t effective_ns = 0;
  char name[32] = {};
  char version[16] = {};
  uint64_t hash = 0;
};

class AutonomyAllocatorNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    AllocatorConfig c;
    const std::string policy = p.get_string("policy", "hysteresis", {"hysteresis", "threshold", "jam_aware"});
    c.policy = policy == "threshold" ? Policy::threshold : policy == "jam_aware" ? Policy::jam_aware : Policy::hysteresis;
    c.f_on = p.get("f_on", c.f_on, 0.0, 200.0);
    c.f_off = p.get("f_off", std::min(c.f_off, c.f_on), 0.0, 200.0);
    c.dwell_s = p.get("dwell_s", c.dwell_s, 0.0, 10.0);
    c.off_delay_s = p.get("off_delay_s", c.off_delay_s, 0.0, 10.0);
    c.ramp_s = p.get("ramp_s", c.ramp_s, 0.0, 10.0);
    c.stop_when_inserted = p.get_bool("stop_when_inserted", c.stop_when_inserted);
    c.require_near_hole = p.get_bool("require_near_hole", c.require_near_hole);
    c.leader_speed_limit = p.get("leader_speed_limit", c.leader_speed_limit, 0.0, 10.0);
    c.stale_timeout_s = 1e-3 * p.get("stale_timeout_ms", 1e3 * c.stale_timeout_s, 1.0, 10000.0);
    try {
      allocator_ = std::make_unique<AutonomyAllocator>(c);
    } catch (const ConfigError& e) {
      throw ConfigError(p.where("f_off") + ": " + p.source() + ": " + e.what());
    }
    half_period_ns_ = static_cast<int64_t>(std::llround(0.5e9 / ctx.rate_hz()));
    contact_in_ = ctx.reader(dds::topics::contact_state());
    status_in_ = ctx.reader(dds::topics::skill_status());
    commands_ = runtime::CommandDispatcher(ctx);
    commands_.on("override", [this](const sa_msg_Command& cmd, int64_t now) { handle_override(cmd, now); });
    if (c.leader_speed_limit > 0.0) leader_in_ = ctx.reader(dds::topics::leader_ee_pose());
    level_out_ = ctx.writer(dds::topics::autonomy_level());
    events_ = runtime::EventWriter(ctx);
    ctx.log().info("policy {}, f_on {} N, f_off {} N, dwell {} s, off delay {} s, ramp {} s", to_string(c.policy),
                   c.f_on, c.f_off, c.dwell_s, c.off_delay_s, c.ramp_s);
  }

  void activate() override {
    allocator_->reset();
    have_contact_ = false;
    last_target_ = 0.0;
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::allocator; }

  void step(const runtime::TickInfo& t) noexcept override {
    const int64_t now = t.now_ns;
    commands_.poll(now);

    sa_msg_ContactState cs{};
    if (contact_in_.take_latest(cs) > 0) {
      contact_ = cs;
      have_contact_ = true;
      contact_rx_ns_ = now;
    }
    // Skill attribution: a status holds from its stamp (the tick from which that skill runs).
    status_in_.take_each([&](const sa_msg_SkillStatus& s, const dds_sample_info_t&) {
      SkillTag tag;
      tag.valid = true;
      tag.effective_ns = s.header.stamp_ns;
      std::memcpy(tag.name, s.skill, sizeof(tag.name));
      std::memcpy(tag.version, s.version, sizeof(tag.version));
      tag.name[sizeof(tag.name) - 1] = tag.version[sizeof(tag.version) - 1] = '\0';
      tag.hash = s.params_hash;
      if (pending_.valid && pending_.effective_ns <= now + half_period_ns_) current_ = pending_;
      pending_ = tag;
    });
    if (pending_.valid && pending_.effective_ns <= now + half_period_ns_) {
      current_ = pending_;
      pending_.valid = false;
    }
    if (leader_in_) {
      sa_msg_EePose lp{};
      if (leader_in_.take_latest(lp) > 0) {
        leader_speed_ = std::sqrt(lp.velocity[0] * lp.velocity[0] + lp.velocity[1] * lp.velocity[1] +
                                  lp.velocity[2] * lp.velocity[2]);
      }
    }

    AllocatorInput in;
    in.dt = t.dt_s;
    in.have_contact = have_contact_;
    in.contact_age_s = have_contact_ ? ns_to_s(now - contact_rx_ns_) : 0.0;
    in.lateral_force = contact_.lateral_force;
    in.inserted = contact_.phase == sa_msg_PHASE_INSERTED;
    in.near_hole = contact_.near_hole;
    in.on_surface = contact_.phase == sa_msg_PHASE_SURFACE;
    in.wedged = contact_.wedged;
    in.jammed = contact_.phase == sa_msg_PHASE_JAMMED;
    in.leader_speed = std::isfinite(leader_speed_) ? leader_speed_ : 0.0;
    allocator_->step(in, out_);

    sa_msg_AutonomyLevel level{};
    level.eta = out_.eta;
    if (current_.valid) {
      std::memcpy(level.skill, current_.name, sizeof(level.skill));
      std::memcpy(level.skill_version, current_.version, sizeof(level.skill_version));
      level.skill_params_hash = current_.hash;
    }
    copy_string(level.reason, to_string(out_.reason));
    level_out_.publish(level, now);

    if ((out_.target > 0.0) != (last_target_ > 0.0)) {
      char detail[256];
      std::snprintf(detail, sizeof(detail), "eta_target=%g reason=%s lateral_force_n=%.3f skill=%s", out_.target,
                    to_string(out_.reason), contact_.lateral_force, current_.valid ? current_.name : "");
      events_.publish("autonomy", detail, out_.target, now);
    }
    last_target_ = out_.target;
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("switches", static_cast<int64_t>(allocator_->switches()));
    r.counter("overrides", static_cast<int64_t>(overrides_));
    r.counter("commands_rejected", static_cast<int64_t>(commands_rejected_));
    char d[128];
    std::snprintf(d, sizeof(d), "eta %.2f (%s)%s", out_.eta, to_string(out_.reason),
                  allocator_->override_value() ? " override" : "");
    r.detail(d);
  }

 private:
  // verb "override", args "eta=0", "eta=1" (any value in [0, 1]) or "eta=auto".
  void handle_override(const sa_msg_Command& c, int64_t now) noexcept {
    char detail[384];
    try {
      const KeyValues kv = parse_key_values(std::string_view(c.args, strnlen(c.args, sizeof(c.args))));
      auto it = kv.find("eta");
      const char* why = nullptr;
      if (it == kv.end()) {
        why = "missing eta=0|1|auto";
      } else if (it->second == "auto") {
        allocator_->set_override(std::nullopt);
      } else {
        const auto v = kv_double(kv, "eta");
        if (!v || !std::isfinite(*v) || *v < 0.0 || *v > 1.0) {
          why = "eta must be a number in [0, 1] or auto";
        } else {
          allocator_->set_override(*v);
        }
      }
      if (why) {
        ++commands_rejected_;
        std::snprintf(detail, sizeof(detail), "request_id=%" PRIu64 " verb=override args=%.255s reason=%s",
                      c.request_id, c.args, why);
        events_.publish("command_rejected", detail, 0.0, now);
        return;
      }
      ++overrides_;
      std::snprintf(detail, sizeof(detail), "request_id=%" PRIu64 " eta=%s", c.request_id, it->second.c_str());
      events_.publish("override", detail, allocator_->override_value().value_or(-1.0), now);
    } catch (...) {
      ++commands_rejected_;
    }
  }

  std::unique_ptr<AutonomyAllocator> allocator_;
  int64_t half_period_ns_ = 500'000;
  dds::Reader<sa_msg_ContactState> contact_in_;
  dds::Reader<sa_msg_SkillStatus> status_in_;
  runtime::CommandDispatcher commands_;
  dds::Reader<sa_msg_EePose> leader_in_;
  dds::Writer<sa_msg_AutonomyLevel> level_out_;
  runtime::EventWriter events_;
  sa_msg_ContactState contact_{};
  bool have_contact_ = false;
  int64_t contact_rx_ns_ = 0;
  double leader_speed_ = 0.0;
  SkillTag current_, pending_;
  AllocatorOutput out_;
  double last_target_ = 0.0;
  uint64_t overrides_ = 0, commands_rejected_ = 0;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"autonomy_allocator", "autonomy level eta from the contact state (threshold, hysteresis or jam_aware policy)",
         [] { return std::make_unique<AutonomyAllocatorNode>(); }});
}

}  // namespace sa::autonomy_allocator
