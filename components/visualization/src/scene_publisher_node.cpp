#include "sa/visualization/scene_publisher_node.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sa/common/key_values.hpp"
#include "sa/dds/task_message.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"
#include "sa/visualization/robot_scene.hpp"

namespace sa::visualization {
namespace {

using robot_model::Vector7;

foxglove_Time to_time(int64_t ns) {
  return foxglove_Time{static_cast<uint32_t>(ns / kNsPerSec), static_cast<uint32_t>(ns % kNsPerSec)};
}

foxglove_Pose3 to_pose(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d p = T.translation();
  return foxglove_Pose3{{p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z(), q.w()}};
}

TaskParts task_parts(const sa_msg_TaskDescription& t) {
  TaskParts p;
  p.shape = t.shape == sa_msg_SHAPE_RECTANGLE ? PegShape::rectangle
            : t.shape == sa_msg_SHAPE_HEXAGON ? PegShape::hexagon
                                              : PegShape::circle;
  p.peg_size = {t.peg_size[0], t.peg_size[1]};
  p.peg_length = t.peg_length;
  p.clearance = t.clearance;
  p.hole_depth = t.hole_depth;
  p.O_T_H = dds::hole_pose(t);
  p.tcp_offset = robot_model::kPandaHandTcpOffset;
  return p;
}

// The sa/tf sample with storage for its strings, built once per scene; each tick only
// writes numbers into it.
struct TransformsSample {
  std::vector<std::string> names;  // parent, child per frame
  std::vector<foxglove_FrameTransform> items;
  foxglove_FrameTransforms msg{};
  std::vector<Eigen::Isometry3d> poses;

  explicit TransformsSample(const RobotScene& s) {
    const auto& f = s.frames();
    names.reserve(2 * f.size());
    for (const auto& x : f) {
      names.push_back(x.parent);
      names.push_back(x.child);
    }
    items.resize(f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      items[i].parent_frame_id = names[2 * i].data();
      items[i].child_frame_id = names[2 * i + 1].data();
    }
    poses.resize(f.size());
    msg.transforms._buffer = items.data();
    msg.transforms._length = static_cast<uint32_t>(items.size());
    msg.transforms._maximum = static_cast<uint32_t>(items.size());
    msg.transforms._release = false;
  }

  void fill(const RobotScene& s, const Vector7& qf, const Vector7& ql, int64_t stamp_ns) noexcept {
    s.transforms(qf, ql, poses);
    const foxglove_Time t = to_time(stamp_ns);
    for (size_t i = 0; i < items.size(); ++i) {
      const Eigen::Quaterniond q(poses[i].linear());
      const Eigen::Vector3d p = poses[i].translation();
      items[i].timestamp = t;
      items[i].translation = {p.x(), p.y(), p.z()};
      items[i].rotation = {q.x(), q.y(), q.z(), q.w()};
    }
  }
};

// The sa/scene sample: one entity per frame that carries visuals.
struct SceneSample {
  std::vector<std::string> strings;
  std::vector<std::vector<foxglove_CubePrimitive>> cubes;
  std::vector<std::vector<foxglove_CylinderPrimitive>> cylinders;
  std::vector<foxglove_SceneEntity> entities;
  foxglove_SceneUpdate msg{};

  explicit SceneSample(const RobotScene& s) {
    std::vector<std::string> frames;
    for (const auto& v : s.visuals()) {
      if (std::find(frames.begin(), frames.end(), v.frame) == frames.end()) frames.push_back(v.frame);
    }
    strings.reserve(frames.size());
    for (const auto& f : frames) strings.push_back(f);
    cubes.resize(frames.size());
    cylinders.resize(frames.size());
    entities.resize(frames.size());
    for (const auto& v : s.visuals()) {
      const auto k = static_cast<size_t>(std::find(frames.begin(), frames.end(), v.frame) - frames.begin());
      const foxglove_ColorRGBA c{v.rgba[0], v.rgba[1], v.rgba[2], v.rgba[3]};
      const foxglove_Vector3 size{v.size.x(), v.size.y(), v.size.z()};
      if (v.shape == ShapeKind::box) {
        cubes[k].push_back(foxglove_CubePrimitive{to_pose(v.pose), size, c});
      } else {
        cylinders[k].push_back(foxglove_CylinderPrimitive{to_pose(v.pose), size, 1.0, 1.0, c});
      }
    }
    for (size_t k = 0; k < frames.size(); ++k) {
      foxglove_SceneEntity& e = entities[k];
      e = foxglove_SceneEntity{};
      e.frame_id = strings[k].data();
      e.id = strings[k].data();
      e.frame_locked = true;
      e.cubes._buffer = cubes[k].data();
      e.cubes._length = e.cubes._maximum = static_cast<uint32_t>(cubes[k].size());
      e.cylinders._buffer = cylinders[k].data();
      e.cylinders._length = e.cylinders._maximum = static_cast<uint32_t>(cylinders[k].size());
    }
    msg.entities._buffer = entities.data();
    msg.entities._length = msg.entities._maximum = static_cast<uint32_t>(entities.size());
  }

  void stamp(int64_t ns) noexcept {
    for (auto& e : entities) e.timestamp = to_time(ns);
  }
};

class ScenePublisherNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    const Eigen::Vector3d leader = p.get_vector<3>("leader_base_xyz", Eigen::Vector3d(0.0, 1.2, 0.0), -10.0, 10.0);
    layout_.world_T_leader = Eigen::Isometry3d(Eigen::Translation3d(leader));
    scene_period_ns_ = s_to_ns(p.get("scene_period_s", 1.0, 0.05, 60.0));
    task_in_ = ctx.reader(dds::topics::task());
    follower_in_ = ctx.reader(dds::topics::follower_robot_state());
    leader_in_ = ctx.reader(dds::topics::leader_robot_state());
    tf_out_ = ctx.writer(dds::topics::frame_transforms());
    scene_out_ = ctx.writer(dds::topics::scene_update());
    urdf_out_ = ctx.writer(dds::topics::robot_description());
  }

  void activate() override { next_scene_ns_ = 0; }

  void step(const runtime::TickInfo& tick) noexcept override {
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0) set_task(task);
    sa_msg_RobotState s{};
    if (follower_in_.take_latest(s) > 0) {
      q_follower_ = Eigen::Map<const Vector7>(s.q);
      have_follower_ = true;
    }
    if (leader_in_.take_latest(s) > 0) q_leader_ = Eigen::Map<const Vector7>(s.q);
    if (!scene_ || !have_follower_) return;
    tf_->fill(*scene_, q_follower_, q_leader_, tick.now_ns);
    tf_out_.write(tf_->msg);
    if (tick.now_ns >= next_scene_ns_) {
      sample_->stamp(tick.now_ns);
      scene_out_.write(sample_->msg);
      next_scene_ns_ = tick.now_ns + scene_period_ns_;
    }
  }

  void report(runtime::StatusReport& r) const noexcept override {
    r.counter("frames", scene_ ? static_cast<int64_t>(scene_->frames().size()) : 0);
    r.detail(scene_ ? "publishing" : "waiting for sa/task and the follower's state");
  }

  double default_rate_hz() const override { return 100.0; }

 private:
  // Once per task (configuration-like work: allocates).
  void set_task(const sa_msg_TaskDescription& t) noexcept {
    sa_msg_TaskDescription same = t;
    same.header = sa_msg_SampleHeader{};
    if (scene_ && std::memcmp(&same, &task_, sizeof same) == 0) return;  // republished, unchanged
    task_ = same;
    try {
      robot_model::RobotDescription arm = robot_model::panda_description();
      auto scene = std::make_unique<RobotScene>(arm, task_parts(t), layout_);
      tf_ = std::make_unique<TransformsSample>(*scene);
      sample_ = std::make_unique<SceneSample>(*scene);
      urdf_text_ = scene->urdf();
      scene_ = std::move(scene);
      sa_msg_RobotDescriptionText d{};
      copy_string(d.name, "shared_assembly");
      copy_string(d.media_type, "application/xml");
      d.data = urdf_text_.data();
      urdf_out_.publish(d, ctx_->clock().now_ns());
      next_scene_ns_ = 0;
      ctx_->log().info("scene_publisher: task {}: {} frames, {} shapes, URDF {} bytes", t.name, scene_->frames().size(),
                       scene_->visuals().size(), urdf_text_.size());
    } catch (const std::exception& e) {
      ctx_->log().error("scene_publisher: task {}: {}", t.name, e.what());
    }
  }

  runtime::ComponentContext* ctx_ = nullptr;
  SceneLayout layout_;
  std::unique_ptr<RobotScene> scene_;
  std::unique_ptr<TransformsSample> tf_;
  std::unique_ptr<SceneSample> sample_;
  std::string urdf_text_;
  sa_msg_TaskDescription task_{};  // the one the scene was built for (header cleared)
  Vector7 q_follower_ = Vector7::Zero(), q_leader_ = robot_model::panda_ready_q();
  bool have_follower_ = false;
  int64_t scene_period_ns_ = kNsPerSec, next_scene_ns_ = 0;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Reader<sa_msg_RobotState> follower_in_, leader_in_;
  dds::Writer<foxglove_FrameTransforms> tf_out_;
  dds::Writer<foxglove_SceneUpdate> scene_out_;
  dds::Writer<sa_msg_RobotDescriptionText> urdf_out_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"scene_publisher", "the 3D view: URDF, Foxglove FrameTransforms of both arms, peg and hole, scene entities",
         [] { return std::make_unique<ScenePublisherNode>(); }});
}

}  // namespace sa::visualization
