#include "sa/state_understanding/state_understanding_node.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "sa/dds/conversions.hpp"
#include "sa/dds/task_message.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/node_io.hpp"
#include "sa/task/task.hpp"
#include "sa/state_understanding/contact_estimator.hpp"

namespace sa::state_understanding {
namespace {

bool same_task(const sa_msg_TaskDescription& a, const sa_msg_TaskDescription& b) {
  auto eq = [](const double* x, const double* y, int n) {
    for (int i = 0; i < n; ++i) {
      if (x[i] != y[i]) return false;
    }
    return true;
  };
  return std::strncmp(a.name, b.name, sizeof(a.name)) == 0 && a.shape == b.shape && eq(a.peg_size, b.peg_size, 2) &&
         a.peg_length == b.peg_length && a.clearance == b.clearance && a.hole_depth == b.hole_depth &&
         a.success_depth == b.success_depth && eq(a.hole_position, b.hole_position, 3) &&
         eq(a.hole_quaternion, b.hole_quaternion, 4) && a.friction == b.friction && eq(a.hole_chamfer, b.hole_chamfer, 2) &&
         eq(a.peg_chamfer, b.peg_chamfer, 2);
}

class StateUnderstandingNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    EstimatorConfig c;
    c.force_cutoff_hz = p.get("force_cutoff_hz", c.force_cutoff_hz, 0.0, 500.0);
    c.contact_on = p.get("contact_force_on", c.contact_on, 0.01, 100.0);
    c.contact_off = p.get("contact_force_off", c.contact_off, 0.0, 100.0);
    c.near_margin = 1e-3 * p.get("near_margin_mm", 1e3 * c.near_margin, 0.0, 200.0);
    c.near_height = 1e-3 * p.get("near_height_mm", 1e3 * c.near_height, 0.0, 200.0);
    c.entry_depth = 1e-3 * p.get("entry_depth_mm", 1e3 * c.entry_depth, 0.0, 50.0);
    c.bore_tolerance = 1e-3 * p.get("bore_tolerance_mm", 1e3 * c.bore_tolerance, 0.0, 50.0);
    c.inserted_margin = 1e-3 * p.get("inserted_margin_mm", 1e3 * c.inserted_margin, 0.0, 50.0);
    c.jam_force = p.get("jam_force", c.jam_force, 0.01, 200.0);
    c.jam_speed = 1e-3 * p.get("jam_speed_mm_s", 1e3 * c.jam_speed, 0.0, 1000.0);
    c.advance_speed = 1e-3 * p.get("advance_speed_mm_s", 1e3 * c.advance_speed, 0.0, 1000.0);
    c.jam_time_s = p.get("jam_time_s", c.jam_time_s, 0.0, 10.0);
    c.jam_moment = p.get("jam_moment_nm", c.jam_moment, 1e-3, 10.0);
    c.debounce_s = p.get("debounce_s", c.debounce_s, 0.0, 1.0);
    stale_timeout_ns_ = s_to_ns(1e-3 * p.get("stale_timeout_ms", 50.0, 1.0, 10000.0));
    try {
      estimator_ = std::make_unique<ContactEstimator>(c);
    } catch (const ConfigError& e) {
      throw ConfigError(p.where("contact_force_off") + ": " + p.source() + ": " + e.what());
    }
    const std::string task = p.get_string("task", "");
    if (!task.empty()) {
      const TaskGeometry g = TaskGeometry::from(task::load_task(task));
      if (!g.valid) throw ConfigError(p.where("task") + ": " + p.source() + ": task '" + task + "' has invalid geometry");
      estimator_->set_task(g);
      task_source_ = "file " + task;
    }

    pose_in_ = ctx.reader(dds::topics::follower_ee_pose());
    wrench_in_ = ctx.reader(dds::topics::follower_ee_wrench());
    task_in_ = ctx.reader(dds::topics::task());
    event_in_ = ctx.reader(dds::topics::event());
    commands_ = runtime::CommandDispatcher(ctx);
    commands_.on("reset", [this](const sa_msg_Command&, int64_t now) { reset_trial(now); });
    state_out_ = ctx.writer(dds::topics::contact_state());
    events_ = runtime::EventWriter(ctx);
    ctx.log().info("task {}", task_source_.empty() ? "from sa/task (waiting)" : task_source_);
  }

  void activate() override {
    estimator_->reset_trial();
    have_pose_ = have_wrench_ = false;
  }

  runtime::TickStage tick_stage() const override { return runtime::TickStage::state_understanding; }

  void step(const runtime::TickInfo& t) noexcept override {
    const int64_t now = t.now_ns;
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0) apply_task(task, now);
    event_in_.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
      if (std::strncmp(e.kind, "trial_start", sizeof(e.kind)) == 0) reset_trial(now);
    });
    commands_.poll(now);

    sa_msg_EePose pose{};
    if (pose_in_.take_latest(pose) > 0) {
      have_pose_ = true;
      pose_rx_ns_ = now;
      in_.p_O = dds::position(pose);
      in_.q_O = dds::orientation(pose);
      in_.velocity_O = dds::velocity(pose);
    }
    sa_msg_Wrench w{};
    if (wrench_in_.take_latest(w) > 0) {
      have_wrench_ = true;
      wrench_rx_ns_ = now;
      in_.f_ext = dds::from_wrench(w);
    }
    if (!have_pose_ || !have_wrench_) return;  // nothing to estimate from yet
    if (now - pose_rx_ns_ > stale_timeout_ns_ || now - wrench_rx_ns_ > stale_timeout_ns_) {
      // Stale input: publish nothing, so that consumers see the contact state go stale.
      ++stale_ticks_;
      return;
    }
    in_.dt = t.dt_s;
    if (!estimator_->step(in_, est_)) return;  // rejected (non-finite), counted by the estimator

    sa_msg_ContactState cs{};
    cs.phase = static_cast<sa_msg_ContactPhase>(static_cast<int>(est_.phase));
    cs.lateral_force = est_.lateral_force;
    cs.axial_force = est_.axial_force;
    cs.depth = est_.depth;
    cs.lateral_offset = est_.lateral_offset;
    cs.near_hole = est_.near_hole;
    cs.first_contact = est_.first_contact;
    cs.tip_moment = est_.tip_moment;
    cs.in_bore = est_.in_bore;
    cs.wedged = est_.wedged;
    state_out_.publish(cs, now);

    char detail[256];
    if (est_.phase_changed) {
      std::snprintf(detail, sizeof(detail),
                    "from=%s to=%s lateral_force_n=%.3f axial_force_n=%.3f depth_mm=%.3f lateral_offset_mm=%.3f",
                    to_string(est_.previous_phase), to_string(est_.phase), est_.lateral_force, est_.axial_force,
                    1e3 * est_.depth, 1e3 * est_.lateral_offset);
      events_.publish("phase", detail, static_cast<double>(static_cast<int>(est_.phase)), now);
    }
    if (est_.first_contact_now) {
      std::snprintf(detail, sizeof(detail), "phase=%s lateral_force_n=%.3f depth_mm=%.3f lateral_offset_mm=%.3f",
                    to_string(est_.phase), est_.lateral_force, 1e3 * est_.depth, 1e3 * est_.lateral_offset);
      events_.publish("first_contact", detail, ns_to_s(now), now);
    }
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("phase_changes", static_cast<int64_t>(estimator_->phase_changes()));
    r.counter("rejected_inputs", static_cast<int64_t>(estimator_->rejected()));
    r.counter("stale_ticks", static_cast<int64_t>(stale_ticks_));
    r.counter("invalid_tasks", static_cast<int64_t>(invalid_tasks_));
    r.counter("trial_resets", static_cast<int64_t>(trial_resets_));
    char d[128];
    std::snprintf(d, sizeof(d), "phase %s, task %s", to_string(est_.phase), estimator_->task().valid ? "known" : "none");
    r.detail(d);
  }

 private:
  // A task sample that differs from the current one (state QoS writers may republish).
  void apply_task(const sa_msg_TaskDescription& t, int64_t now) noexcept {
    if (have_task_msg_ && same_task(t, last_task_)) return;
    last_task_ = t;
    have_task_msg_ = true;
    const TaskGeometry g = dds::task_message_valid(t) ? TaskGeometry::from(dds::task_from_message(t)) : TaskGeometry{};
    if (!g.valid) {
      ++invalid_tasks_;
      char detail[128];
      std::snprintf(detail, sizeof(detail), "topic=sa/task task=%.15s reason=invalid_geometry", t.name);
      events_.publish("input_rejected", detail, 0.0, now);
      return;
    }
    estimator_->set_task(g);
    reset_trial(now);
  }

  void reset_trial(int64_t) noexcept {
    estimator_->reset_trial();
    ++trial_resets_;
  }

  std::unique_ptr<ContactEstimator> estimator_;
  std::string task_source_;
  int64_t stale_timeout_ns_ = 50'000'000;
  dds::Reader<sa_msg_EePose> pose_in_;
  dds::Reader<sa_msg_Wrench> wrench_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Reader<sa_msg_Event> event_in_;
  runtime::CommandDispatcher commands_;
  dds::Writer<sa_msg_ContactState> state_out_;
  runtime::EventWriter events_;
  sa_msg_TaskDescription last_task_{};
  bool have_task_msg_ = false;
  EstimatorInput in_;
  ContactEstimate est_;
  bool have_pose_ = false, have_wrench_ = false;
  int64_t pose_rx_ns_ = 0, wrench_rx_ns_ = 0;
  uint64_t stale_ticks_ = 0, invalid_tasks_ = 0, trial_resets_ = 0;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"state_understanding", "contact phase, lateral/axial force and insertion depth from EE pose and wrench",
         [] { return std::make_unique<StateUnderstandingNode>(); }});
}

}  // namespace sa::state_understanding
