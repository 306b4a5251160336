#include "sa/camera_relay/camera_relay_node.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <numbers>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/camera_relay/encoder.hpp"
#include "sa/camera_relay/frame_source.hpp"
#include "sa/camera_relay/scene.hpp"
#include "sa/camera_relay/v4l2.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/stats.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"
#include "sa/task/task.hpp"
#include "sa/camera_relay/task_scene.hpp"

namespace sa::camera_relay {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kMaxCameras = 8;
constexpr size_t kMaxCameraName = 16;  // counter names are "<counter>_<camera>", at most 31 chars

// The task topic carries everything but the fixture margin and the TCP offset (kept).
SceneGeometry geometry_from_msg(const sa_msg_TaskDescription& m, const SceneGeometry& keep) {
  SceneGeometry g = keep;
  g.shape = m.shape == sa_msg_SHAPE_RECTANGLE ? BoreShape::rectangle
            : m.shape == sa_msg_SHAPE_HEXAGON ? BoreShape::hexagon
                                              : BoreShape::circle;
  g.peg_size = {m.peg_size[0], m.peg_size[1]};
  g.peg_length = m.peg_length;
  g.clearance = m.clearance;
  g.hole_depth = m.hole_depth;
  Eigen::Quaterniond q(m.hole_quaternion[3], m.hole_quaternion[0], m.hole_quaternion[1], m.hole_quaternion[2]);
  g.O_T_H = Eigen::Isometry3d::Identity();
  if (q.norm() > 1e-9) g.O_T_H.linear() = q.normalized().toRotationMatrix();
  g.O_T_H.translation() = Eigen::Vector3d(m.hole_position[0], m.hole_position[1], m.hole_position[2]);
  return g;
}

bool same_geometry(const SceneGeometry& a, const SceneGeometry& b) {
  return a.shape == b.shape && a.peg_size == b.peg_size && a.peg_length == b.peg_length && a.clearance == b.clearance &&
         a.hole_depth == b.hole_depth && a.O_T_H.isApprox(b.O_T_H, 1e-12);
}

void lower_thread_priority(int nice_value, const std::string& name) {
  // Workers must never compete with 1 kHz loops at real-time priority: SCHED_OTHER, niced.
  sched_param sp{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  if (nice_value != 0) setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice_value);
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

// ---- camera_relay ------------------------------------------------------------------------

struct CameraSpec {
  std::string name;
  std::string source;
  Intrinsics k;
  OutputFormat format = OutputFormat::jpeg;
  int quality = 80;
  bool reencode = false;
  Eigen::Isometry3d O_T_C = Eigen::Isometry3d::Identity();
  bool pose_known = false;
  V4l2Config v4l2;
  FilesSourceConfig files;
};

struct Camera {
  CameraSpec spec;
  std::unique_ptr<FrameSource> source;
  SimSource* sim = nullptr;
  FilesSource* files = nullptr;
  V4l2Source* v4l2 = nullptr;
  std::unique_ptr<FrameEncoder> encoder;
  dds::Writer<foxglove_CompressedImage> image_out;
  dds::Writer<sa_msg_CameraFrameInfo> frame_info_out;
  dds::Writer<sa_msg_CameraInfo> info_out;
  std::string format_name;  // CompressedImage.format, owned here (no per-frame allocation)
  std::string frame_id;

  // Worker hand-over (real-time executor).
  std::thread worker;
  std::mutex mutex;
  std::condition_variable cv;
  bool pending = false;
  bool stop = false;
  int64_t pending_ns = 0;
  SimSnapshot pending_snapshot;

  // Counters (written by the worker, read by report()); `errors` counts encode and write
  // failures, the source counts its own.
  std::atomic<uint64_t> captured{0}, encoded{0}, published{0}, errors{0}, overruns{0}, last_bytes{0};
  mutable std::mutex stats_mutex;
  Histogram render_ms{100.0, 1000};
  Histogram encode_ms{100.0, 1000};
  int warnings_logged = 0;
};

class CameraRelayNode final : public runtime::Component {
 public:
  double default_rate_hz() const override { return 30.0; }

  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    enabled_ = p.get_bool("enabled", true);
    const std::string task_name = p.get_string("task", "C");
    worker_nice_ = static_cast<int>(p.get_int("worker_nice", 10, -20, 19));
    draw_arm_ = p.get_bool("draw_arm", true);
    const double timeout_s = p.get("device_timeout_s", 0.5, 0.01, 10.0);
    device_timeout_ns_ = s_to_ns(timeout_s);
    geometry_ = scene_geometry(task::load_task(task_name));

    const YAML::Node list = p.raw("cameras");
    if (!enabled_) {
      // Present in the deployment but switched off (e.g. lockstep study runs): no endpoints.
      ctx.log().info("cameras disabled (enabled: false)");
      return;
    }
    bool any_sim = false;
    for (const auto& s : camera_specs(ctx, p, list)) {
      cameras_.push_back(open_camera(ctx, s, p.source() + ": camera '" + s.name + "'"));
      any_sim = any_sim || s.source == "sim";
    }
    if (any_sim) {
      model_ = std::make_unique<robot_model::RobotModel>(robot_model::panda_description());
      scene_ = std::make_shared<const SceneModel>(geometry_, *model_);
      // The arm state only matters at frame rate: no deadline on this 1 kHz topic.
      dds::QosOptions o = ctx.qos_for(dds::topics::follower_joint_state().name);
      o.disable_deadline = true;
      joint_in_ = dds::Reader<sa_msg_JointState>(ctx.participant(), dds::topics::follower_joint_state(), o);
      task_in_ = ctx.reader(dds::topics::task());
    }
  }

  void activate() override {
    for (auto& c : cameras_) publish_camera_info(*c);
    if (ctx_->lockstep()) return;
    for (auto& c : cameras_) {
      Camera* cam = c.get();
      {
        std::lock_guard lock(cam->mutex);
        cam->stop = false;
        cam->pending = false;
      }
      cam->worker = std::thread([this, cam] { worker(*cam); });
    }
  }

  void deactivate() override {
    for (auto& c : cameras_) {
      {
        std::lock_guard lock(c->mutex);
        c->stop = true;
      }
      c->cv.notify_all();
      if (c->worker.joinable()) c->worker.join();
    }
  }

  void shutdown() override {
    deactivate();
    for (auto& c : cameras_) c->source->stop();
  }

  void step(const runtime::TickInfo& t) noexcept override {
    if (!enabled_) return;
    if (scene_) update_scene();
    for (auto& c : cameras_) {
      if (ctx_->lockstep()) {
        if (c->sim != nullptr) c->sim->set_snapshot(snapshot_);
        process(*c, t.now_ns);
        continue;
      }
      if (c->source->device_paced()) continue;  // the worker waits on the device itself
      {
        std::lock_guard lock(c->mutex);
        if (c->pending) ++c->overruns;  // the previous frame has not started yet: replace it
        c->pending = true;
        c->pending_ns = t.now_ns;
        c->pending_snapshot = snapshot_;
      }
      c->cv.notify_one();
    }
  }

  void report(runtime::StatusReport& r) const noexcept override {
    char name[32];
    const auto counter = [&](const char* what, const std::string& cam, uint64_t v) {
      std::snprintf(name, sizeof(name), "%s_%s", what, cam.c_str());
      r.counter(name, static_cast<int64_t>(v));
    };
    for (const auto& c : cameras_) {
      const std::string& n = c->spec.name;
      counter("captured", n, c->captured.load());
      counter("encoded", n, c->encoded.load());
      counter("published", n, c->published.load());
      counter("errors", n, c->errors.load() + c->source->errors());
      counter("overruns", n, c->overruns.load());
      counter("bytes", n, c->last_bytes.load());
      {
        std::lock_guard lock(c->stats_mutex);
        if (c->sim != nullptr) counter("render_p99_us", n, static_cast<uint64_t>(1e3 * c->render_ms.percentile(0.99)));
        counter("encode_p99_us", n, static_cast<uint64_t>(1e3 * c->encode_ms.percentile(0.99)));
      }
      if (c->files != nullptr) counter("bad_files", n, c->files->skipped_files());
      if (c->v4l2 != nullptr) counter("dropped", n, c->v4l2->dropped());
    }
    if (!enabled_) {
      r.detail("disabled");
      return;
    }
    r.detail(scene_updates_ > 0 ? "scene from sa/task" : "scene from the task parameter");
  }

 private:
  // The cameras: parameter `list` (default: a left and a right sim camera), names unique.
  std::vector<CameraSpec> camera_specs(runtime::ComponentContext& ctx, Params& p, const YAML::Node& list) {
    std::vector<CameraSpec> specs;
    if (list) {
      if (!list.IsSequence() || list.size() == 0) {
        throw ConfigError(p.where("cameras") + ": " + p.source() + ": parameter 'cameras' must be a non-empty list");
      }
      if (list.size() > kMaxCameras) {
        throw ConfigError(fmt::format("{}: {}: at most {} cameras per camera_relay", p.where("cameras"), p.source(),
                                      kMaxCameras));
      }
      for (size_t i = 0; i < list.size(); ++i) {
        Params cp(list[i], fmt::format("{}.cameras[{}]", p.source(), i), p.file());
        specs.push_back(parse_camera(cp, i));
        cp.finish();
      }
    } else {
      Params left(YAML::Load("{name: left, azimuth_deg: 75}"), p.source() + " (default camera left)");
      Params right(YAML::Load("{name: right, azimuth_deg: 15}"), p.source() + " (default camera right)");
      specs.push_back(parse_camera(left, 0));
      specs.push_back(parse_camera(right, 1));
    }
    std::set<std::string> names;
    for (const auto& s : specs) {
      if (!names.insert(s.name).second) throw ConfigError(p.source() + ": camera name '" + s.name + "' appears twice");
      if (s.source == "v4l2" && ctx.lockstep()) {
        throw ConfigError(p.source() + ": camera '" + s.name +
                          "': the v4l2 source needs the realtime executor (a device runs on wall time)");
      }
    }
    return specs;
  }

  // Starts the camera's source (a missing device is a configuration error), its encoder and writers.
  std::unique_ptr<Camera> open_camera(runtime::ComponentContext& ctx, const CameraSpec& s, const std::string& where) {
    auto cam = std::make_unique<Camera>();
    cam->spec = s;
    cam->frame_id = s.name;
    cam->format_name = std::string(to_string(s.format));
    if (s.source == "sim") {
      auto src = std::make_unique<SimSource>(s.k, s.O_T_C);
      cam->sim = src.get();
      cam->source = std::move(src);
    } else if (s.source == "files") {
      auto src = std::make_unique<FilesSource>(s.files);
      cam->files = src.get();
      cam->source = std::move(src);
    } else {
      auto src = std::make_unique<V4l2Source>(s.v4l2, ctx.clock(), where);
      cam->v4l2 = src.get();
      cam->source = std::move(src);
    }
    cam->source->start();  // devices are opened now, so that a missing one is a configuration error
    if (cam->v4l2 != nullptr) adopt_device_mode(ctx, *cam);
    cam->encoder = std::make_unique<FrameEncoder>(s.format, s.quality, cam->spec.k.width, cam->spec.k.height, s.reencode);
    cam->image_out = ctx.writer(dds::topics::camera_image(s.name));
    cam->frame_info_out = ctx.writer(dds::topics::camera_frame_info(s.name));
    cam->info_out = ctx.writer(dds::topics::camera_info(s.name));
    ctx.log().info("camera {}: source {}, {}x{}, {} q{}", s.name, s.source, cam->spec.k.width, cam->spec.k.height,
                   cam->format_name, s.quality);
    return cam;
  }

  // Logs the mode a v4l2 device negotiated and scales the configured intrinsics to its size.
  static void adopt_device_mode(runtime::ComponentContext& ctx, Camera& cam) {
    const CameraSpec& s = cam.spec;
    const V4l2Choice& got = cam.v4l2->negotiated();
    ctx.log().info("camera {}: {} ({}) {} {}x{} @ {:.1f} fps{}", s.name, s.v4l2.device, cam.v4l2->card(),
                   fourcc_string(got.fourcc), got.width, got.height, got.fps,
                   got.exact ? "" : " (not the requested mode)");
    if (static_cast<int>(got.width) == s.k.width && static_cast<int>(got.height) == s.k.height) return;
    const double sx = static_cast<double>(got.width) / s.k.width, sy = static_cast<double>(got.height) / s.k.height;
    Intrinsics& k = cam.spec.k;
    k.fx *= sx;
    k.cx = (k.cx + 0.5) * sx - 0.5;
    k.fy *= sy;
    k.cy = (k.cy + 0.5) * sy - 0.5;
    k.width = static_cast<int>(got.width);
    k.height = static_cast<int>(got.height);
  }

  CameraSpec parse_camera(Params& cp, size_t index) {
    CameraSpec s;
    s.name = cp.get_string("name", index == 0 ? "left" : index == 1 ? "right" : "cam" + std::to_string(index));
    if (s.name.empty() || s.name.size() > kMaxCameraName ||
        s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos) {
      throw ConfigError(cp.where("name") + ": " + cp.source() + ": camera name '" + s.name +
                        "' must be 1-16 characters of a-z, 0-9, _ (it becomes part of the topic names)");
    }
    s.source = cp.get_string("source", "sim", {"sim", "v4l2", "files"});
    const int w = static_cast<int>(cp.get_int("width", 640, 16, 4096));
    const int h = static_cast<int>(cp.get_int("height", 480, 16, 4096));
    if (w % 2 != 0) throw ConfigError(cp.where("width") + ": " + cp.source() + ": width must be even");
    const double f = cp.get("f", 600.0 * w / 640.0, 1.0, 1e5);
    s.k = Intrinsics::centred(w, h, f);
    s.k.fx = cp.get("fx", f, 1.0, 1e5);
    s.k.fy = cp.get("fy", f, 1.0, 1e5);
    s.k.cx = cp.get("cx", s.k.cx, -1e4, 1e4);
    s.k.cy = cp.get("cy", s.k.cy, -1e4, 1e4);
    s.format = output_format_from_string(cp.get_string("format", "jpeg", {"jpeg", "raw"}), cp.source());
    s.quality = static_cast<int>(cp.get_int("quality", 80, 1, 100));

    // Pose: explicit (position_m + look_at_m, base frame O) or, for sim cameras, placed
    // around the hole (azimuth/elevation/distance from a target point in the hole frame).
    if (cp.has("position_m") || cp.has("look_at_m")) {
      const auto pos = cp.get_list("position_m", {}, 3, -10.0, 10.0);
      const auto at = cp.get_list("look_at_m", {}, 3, -10.0, 10.0);
      const Eigen::Vector3d e(pos[0], pos[1], pos[2]), t(at[0], at[1], at[2]);
      if ((t - e).norm() < 1e-6 || (t - e).normalized().cross(Eigen::Vector3d::UnitZ()).norm() < 1e-6) {
        throw ConfigError(cp.where("look_at_m") + ": " + cp.source() +
                          ": look_at_m must differ from position_m and not be straight above or below it");
      }
      s.O_T_C = look_at(e, t);
      s.pose_known = true;
    } else if (s.source == "sim") {
      CameraPlacement pl;
      pl.azimuth = cp.get("azimuth_deg", index == 0 ? 75.0 : 15.0, -360.0, 360.0) * kDeg;
      pl.elevation = cp.get("elevation_deg", 30.0, 1.0, 89.0) * kDeg;
      pl.distance = cp.get("distance_m", 0.35, 0.05, 5.0);
      const auto tgt = cp.get_list("target_m", {0.0, 0.0, 0.02}, 3, -2.0, 2.0);
      pl.target_H = Eigen::Vector3d(tgt[0], tgt[1], tgt[2]);
      s.O_T_C = place_camera(geometry_.O_T_H, pl);
      s.pose_known = true;
    }
    if (s.source == "v4l2") {
      s.v4l2.device = cp.get_string("device", "/dev/video0");
      s.v4l2.request.width = static_cast<uint32_t>(w);
      s.v4l2.request.height = static_cast<uint32_t>(h);
      s.v4l2.request.fps = cp.get("fps", 30.0, 1.0, 240.0);
      s.v4l2.request.pixel_format = cp.get_string("pixel_format", "auto", {"auto", "mjpeg", "yuyv"});
      s.v4l2.buffers = static_cast<int>(cp.get_int("buffers", 4, 2, 32));
      s.reencode = cp.get_bool("reencode", false);
    } else if (s.source == "files") {
      s.files.path = cp.get_string("path", "");
      if (s.files.path.empty()) throw ConfigError(cp.where("path") + ": " + cp.source() + ": the files source needs 'path'");
      s.files.fps = cp.get("fps", ctx_->rate_hz() > 0 ? ctx_->rate_hz() : 30.0, 0.01, 1000.0);
      s.files.loop = cp.get_bool("loop", true);
    }
    return s;
  }

  void update_scene() noexcept {
    sa_msg_TaskDescription task{};
    if (task_in_.take_latest(task) > 0) {
      try {
        const SceneGeometry g = geometry_from_msg(task, geometry_);
        if (!same_geometry(g, geometry_)) {
          // Rare (a new task): rebuilding the meshes allocates, outside the steady state.
          auto scene = std::make_shared<const SceneModel>(g, *model_);
          geometry_ = g;
          scene_ = std::move(scene);
          ++scene_updates_;
          ctx_->log().info("scene: task '{}' from sa/task", task.name);
        }
      } catch (const std::exception& e) {
        ctx_->log().warn("scene: ignoring the task description on sa/task: {}", e.what());
      }
    }
    snapshot_.scene = scene_;
    snapshot_.draw_arm = draw_arm_;
    sa_msg_JointState js{};
    if (joint_in_.take_latest(js) > 0) {
      const robot_model::Vector7 q = Eigen::Map<const robot_model::Vector7>(js.q);
      if (q.allFinite()) {
        snapshot_.arm = arm_pose(*model_, q, model_data_);
        snapshot_.have_arm = true;
      }
    }
  }

  void worker(Camera& c) noexcept {
    lower_thread_priority(worker_nice_, "cam-" + c.spec.name);
    const bool device = c.source->device_paced();
    for (;;) {
      int64_t now_ns = 0;
      {
        std::unique_lock lock(c.mutex);
        if (device) {
          if (c.stop) return;
        } else {
          c.cv.wait(lock, [&] { return c.stop || c.pending; });
          if (c.stop) return;
          c.pending = false;
          now_ns = c.pending_ns;
          if (c.sim != nullptr) c.sim->set_snapshot(c.pending_snapshot);
        }
      }
      if (device) now_ns = ctx_->clock().now_ns();
      process(c, now_ns);
    }
  }

  void process(Camera& c, int64_t now_ns) noexcept {
    Frame frame;
    const CaptureStatus st = c.source->capture(now_ns, device_timeout_ns_, frame);
    if (st != CaptureStatus::frame) {
      if (st == CaptureStatus::error) log_warning(c, c.source->take_warning());  // counted by the source
      return;
    }
    ++c.captured;
    EncodedFrame enc;
    if (!c.encoder->encode(frame, enc)) {
      ++c.errors;
      log_warning(c, "encoding failed: " + c.encoder->error());
      return;
    }
    ++c.encoded;
    {
      std::lock_guard lock(c.stats_mutex);
      if (c.sim != nullptr) c.render_ms.add(c.sim->last_render_ms());
      c.encode_ms.add(enc.encode_ms);
    }
    if (c.files != nullptr) log_warning(c, c.source->take_warning());  // skipped files before this one

    foxglove_CompressedImage img{};
    img.timestamp.sec = static_cast<uint32_t>(now_or_capture(frame) / kNsPerSec);
    img.timestamp.nsec = static_cast<uint32_t>(now_or_capture(frame) % kNsPerSec);
    img.frame_id = c.frame_id.data();
    img.format = c.format_name.data();
    // The sample points at the encoder's buffer: serialised by dds_write, never freed by DDS.
    img.data._buffer = const_cast<uint8_t*>(enc.bytes.data());
    img.data._length = static_cast<uint32_t>(enc.bytes.size());
    img.data._maximum = img.data._length;
    img.data._release = false;
    const bool ok = c.image_out.write(img);
    sa_msg_CameraFrameInfo info{};
    copy_string(info.camera, c.spec.name);
    info.width = static_cast<uint32_t>(enc.width);
    info.height = static_cast<uint32_t>(enc.height);
    copy_string(info.format, c.format_name);
    info.encoded_bytes = static_cast<uint32_t>(enc.bytes.size());
    info.encode_ms = enc.encode_ms;
    c.frame_info_out.publish(info, frame.capture_ns);
    c.last_bytes = enc.bytes.size();
    if (ok) {
      ++c.published;
    } else {
      ++c.errors;
    }
  }

  static int64_t now_or_capture(const Frame& f) { return f.capture_ns < 0 ? 0 : f.capture_ns; }

  void log_warning(Camera& c, const std::string& w) noexcept {
    if (w.empty()) return;
    // Warn for the first few problems, then only count (errors_<camera> in the status).
    if (c.warnings_logged < 5) {
      ctx_->log().warn("camera {}: {}{}", c.spec.name, w,
                       ++c.warnings_logged == 5 ? " (further problems are only counted in errors_" + c.spec.name + ")" : "");
    }
  }

  void publish_camera_info(Camera& c) {
    sa_msg_CameraInfo m{};
    copy_string(m.camera, c.spec.name);
    m.width = static_cast<uint32_t>(c.spec.k.width);
    m.height = static_cast<uint32_t>(c.spec.k.height);
    const Eigen::Matrix3d K = c.spec.k.K();
    for (int i = 0; i < 9; ++i) m.K[i] = K(i / 3, i % 3);
    const Eigen::Vector3d p = c.spec.O_T_C.translation();
    const Eigen::Quaterniond q(c.spec.O_T_C.linear());
    for (int i = 0; i < 3; ++i) m.O_T_C_position[i] = p[i];
    m.O_T_C_quaternion[0] = q.x();
    m.O_T_C_quaternion[1] = q.y();
    m.O_T_C_quaternion[2] = q.z();
    m.O_T_C_quaternion[3] = q.w();
    c.info_out.publish(m, ctx_->clock().now_ns());
  }

  runtime::ComponentContext* ctx_ = nullptr;
  std::vector<std::unique_ptr<Camera>> cameras_;
  SceneGeometry geometry_;
  std::unique_ptr<robot_model::RobotModel> model_;
  robot_model::ModelData model_data_;
  std::shared_ptr<const SceneModel> scene_;
  SimSnapshot snapshot_;
  dds::Reader<sa_msg_JointState> joint_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  bool enabled_ = true;
  int worker_nice_ = 10;
  bool draw_arm_ = true;
  int64_t device_timeout_ns_ = 500 * kNsPerMs;
  uint64_t scene_updates_ = 0;
};

// ---- camera_monitor ----------------------------------------------------------------------

class CameraMonitorNode final : public runtime::Component {
 public:
  double default_rate_hz() const override { return 10.0; }

  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    const auto names = p.get_strings("cameras", {"left", "right"});
    if (names.empty() || names.size() > 5) {
      throw ConfigError(p.where("cameras") + ": " + p.source() + ": 'cameras' must list 1 to 5 camera names");
    }
    ReceiverOptions o;
    o.late_s = 1e-3 * p.get("late_ms", 100.0, 1.0, 60000.0);
    o.keep_frames = false;
    receiver_ = std::make_unique<CameraReceiver>(ctx.participant(), ctx.clock(), o);
    for (const auto& n : names) {
      receiver_->add_camera(n, ctx.reader(dds::topics::camera_image(n)), ctx.reader(dds::topics::camera_frame_info(n)));
    }
  }
  void activate() override {
    if (!ctx_->lockstep()) receiver_->start();
  }
  void deactivate() override { receiver_->stop(); }
  void step(const runtime::TickInfo&) noexcept override {
    if (ctx_->lockstep()) receiver_->poll();
  }
  void report(runtime::StatusReport& r) const noexcept override {
    try {
      char name[32];
      for (const auto& s : receiver_->stats()) {
        const auto counter = [&](const char* what, int64_t v) {
          std::snprintf(name, sizeof(name), "%s_%s", what, s.camera.c_str());
          r.counter(name, v);
        };
        counter("received", static_cast<int64_t>(s.received));
        counter("late", static_cast<int64_t>(s.late));
        counter("missed", static_cast<int64_t>(s.missed));
        counter("fps_x100", std::llround(100.0 * s.fps));
        counter("latency_p50_us", std::llround(1e3 * s.latency_ms_p50));
        counter("latency_p99_us", std::llround(1e3 * s.latency_ms_p99));
      }
    } catch (...) {
    }
  }

 private:
  runtime::ComponentContext* ctx_ = nullptr;
  std::unique_ptr<CameraReceiver> receiver_;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"camera_relay", "cameras: sim renderer, V4L2 or image files -> JPEG -> sa/camera/<name>/image (30 Hz)",
         [] { return std::make_unique<CameraRelayNode>(); }});
  r.add({"camera_monitor", "camera stream receiver: received, late, missed frames, fps and latency in the status",
         [] { return std::make_unique<CameraMonitorNode>(); }});
}

}  // namespace sa::camera_relay
