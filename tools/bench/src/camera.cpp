#include "sa/bench/camera.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <cmath>
#include <numbers>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sa/camera_relay/camera_relay_node.hpp"
#include "sa/camera_relay/image_io.hpp"
#include "sa/camera_relay/jpeg.hpp"
#include "sa/camera_relay/scene.hpp"
#include "sa/common/error.hpp"
#include "sa/common/stats.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/task/task.hpp"
#include "sa/camera_relay/task_scene.hpp"

namespace sa::camera_relay {
namespace {

constexpr double kAzimuthsDeg[] = {75.0, 15.0, 165.0, -75.0};
const char* const kNames[] = {"left", "right", "cam2", "cam3"};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// Joint configurations taking the peg from 50 mm above the hole to 25 mm inside, and back.
std::vector<robot_model::Vector7> insertion_path(const task::Task& task, const SceneGeometry& g, int n) {
  robot_model::RobotModel model(robot_model::panda_description());
  robot_model::ModelData d;
  std::vector<robot_model::Vector7> qs;
  robot_model::Vector7 seed = robot_model::panda_ready_q();
  for (int i = 0; i < n; ++i) {
    const double s = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * i / n);
    Eigen::Isometry3d H_T_EE(Eigen::Translation3d(0.0, 0.0, 0.05 - 0.075 * s));
    H_T_EE.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    robot_model::Vector7 q;
    model.inverse_kinematics(task.O_T_H * H_T_EE * g.F_T_EE().inverse(), seed, q, d);
    qs.push_back(q);
    seed = q;
  }
  return qs;
}

void micro(const CameraBenchOptions& o, const task::Task& task, CameraBenchResult& r) {
  const SceneGeometry g = scene_geometry(task);
  robot_model::RobotModel arm(robot_model::panda_description());
  robot_model::ModelData d;
  SceneModel scene(g, arm);
  const Intrinsics k = Intrinsics::centred(o.width, o.height, 600.0 * o.width / 640.0);
  Renderer renderer(k, scene.max_vertices());
  JpegEncoder enc(o.quality, o.width, o.height);
  const auto path = insertion_path(task, g, o.micro_frames);
  std::vector<double> render_ms, encode_ms, bytes;
  for (int c = 0; c < o.cameras; ++c) {
    CameraPlacement p;
    p.azimuth = kAzimuthsDeg[c] * std::numbers::pi / 180.0;
    const Eigen::Isometry3d O_T_C = place_camera(g.O_T_H, p);
    for (const auto& q : path) {
      const ArmPose pose = arm_pose(arm, q, d);
      const int64_t t0 = monotonic_now_ns();
      scene.render(renderer, O_T_C, pose);
      const int64_t t1 = monotonic_now_ns();
      std::span<const uint8_t> out;
      if (!enc.encode_rgb(renderer.image().pixels.data(), o.width, o.height, out)) throw RuntimeError(enc.error());
      const int64_t t2 = monotonic_now_ns();
      render_ms.push_back(1e-6 * static_cast<double>(t1 - t0));
      encode_ms.push_back(1e-6 * static_cast<double>(t2 - t1));
      bytes.push_back(static_cast<double>(out.size()));
    }
  }
  r.render_ms_mean = mean(render_ms);
  r.render_ms_p99 = percentile(render_ms, 0.99);
  r.encode_ms_mean = mean(encode_ms);
  r.encode_ms_p99 = percentile(encode_ms, 0.99);
  r.jpeg_bytes_mean = mean(bytes);
}

// Runs `argv` with stdout into a pipe; returns the output, the exit status in `status`.
std::string run_child(const std::vector<std::string>& args, int& status, pid_t& pid_out,
                      const std::function<void()>& while_running) {
  std::vector<char*> argv;  // built before fork: the child may only exec
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) throw RuntimeError("pipe() failed");
  const pid_t pid = fork();
  if (pid < 0) throw RuntimeError("fork() failed");
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    execv(argv[0], argv.data());
    _exit(127);
  }
  pid_out = pid;
  close(fds[1]);
  std::string out;
  std::thread reader([&] {
    char buf[4096];
    for (;;) {
      const ssize_t n = read(fds[0], buf, sizeof(buf));
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
    }
  });
  while_running();
  waitpid(pid, &status, 0);
  reader.join();
  close(fds[0]);
  return out;
}

void end_to_end(const CameraBenchOptions& o, const task::Task& task, CameraBenchResult& r) {
  const uint32_t domain = o.domain != 0 ? o.domain : static_cast<uint32_t>(20 + getpid() % 180);
  std::string cams;
  std::string names;
  for (int c = 0; c < o.cameras; ++c) {
    cams += fmt::format("            - {{name: {}, width: {}, height: {}, quality: {}, azimuth_deg: {}}}\n", kNames[c],
                        o.width, o.height, o.quality, kAzimuthsDeg[c]);
    names += std::string(c ? "," : "") + kNames[c];
  }
  const std::string yaml = fmt::format(
      "name: bench_camera\nexecutor: realtime\ndomain: {}\nprocesses:\n  - name: cameras\n    components:\n"
      "      - type: camera_relay\n        name: cameras\n        rate_hz: {}\n        params:\n"
      "          task: {}\n          cameras:\n{}",
      domain, o.fps, task.source.empty() ? task.name : task.source, cams);
  register_components(runtime::ComponentRegistry::instance());
  runtime::HostOptions ho;
  ho.install_signal_handlers = false;
  runtime::ProcessHost host(runtime::parse_deployment(yaml, "bench_camera.yaml"), "", ho);
  host.configure();

  // The arm moves the peg in and out of the hole (a 4 s cycle) so that frames change.
  const SceneGeometry g = scene_geometry(task);
  const auto path = insertion_path(task, g, 400);
  std::atomic<bool> stop_arm{false};
  dds::Writer<sa_msg_JointState> arm_out(host.participant(), dds::topics::follower_joint_state(), {}, "bench_arm");
  std::thread arm([&] {
    size_t i = 0;
    while (!stop_arm.load()) {
      sa_msg_JointState js{};
      Eigen::Map<robot_model::Vector7>(js.q) = path[i++ % path.size()];
      arm_out.publish(js, wall_now_ns());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  std::thread runner([&] { host.run(); });

  const double wait_s = 15.0;
  const std::vector<std::string> args = {o.self_exe,   "camera", "stat",   "--cams",
                                         names,        "--domain", std::to_string(domain), "--duration",
                                         fmt::format("{}", o.duration_s), "--wait", fmt::format("{}", wait_s), "--json"};
  int status = 0;
  pid_t child = 0;
  double cpu0 = 0, cpu1 = 0;
  int64_t w0 = 0, w1 = 0;
  const std::string out = run_child(args, status, child, [&] {
    // CPU of this process over most of the child's measurement window (after discovery).
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    cpu0 = cpu_seconds();
    w0 = monotonic_now_ns();
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(1.0, o.duration_s - 2.0)));
    cpu1 = cpu_seconds();
    w1 = monotonic_now_ns();
  });
  stop_arm = true;
  arm.join();
  host.stop_token().request("benchmark done");
  runner.join();
  r.cpu_percent = 100.0 * (cpu1 - cpu0) / ns_to_s(w1 - w0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    r.note = fmt::format("receiver `sa camera stat` failed (status {}): {}", status, out);
    return;
  }
  // The receiver prints one JSON document (sa camera stat --json).
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("cameras") || !j["cameras"].is_array()) {
    r.note = "cannot parse the receiver's output: " + out;
    return;
  }
  r.end_to_end = true;
  r.sustained_fps_min = 1e9;
  r.publisher_fps_min = 1e9;
  auto number = [](const nlohmann::json& c, const char* key) {
    const auto it = c.find(key);
    return it != c.end() && it->is_number() ? it->get<double>() : 0.0;
  };
  auto count = [](const nlohmann::json& c, const char* key) {
    const auto it = c.find(key);
    return it != c.end() && it->is_number_unsigned() ? it->get<uint64_t>() : uint64_t{0};
  };
  for (const auto& c : j["cameras"]) {
    const double fps = number(c, "sustained_fps");
    r.sustained_fps.push_back(fps);
    r.sustained_fps_min = std::min(r.sustained_fps_min, fps);
    r.publisher_fps_min = std::min(r.publisher_fps_min, number(c, "publisher_fps"));
    r.latency_ms_p50 = std::max(r.latency_ms_p50, number(c, "latency_ms_p50"));
    r.latency_ms_p99 = std::max(r.latency_ms_p99, number(c, "latency_ms_p99"));
    r.received += count(c, "received");
    r.late += count(c, "late");
    r.missed += count(c, "missed");
  }
  if (r.sustained_fps.empty()) {
    r.end_to_end = false;
    r.note = "the receiver saw no camera";
  }
  if (!j.value("all_seen", false)) r.note = "some camera delivered nothing within the receiver's wait";
}

}  // namespace

CameraBenchResult run_camera_bench(const CameraBenchOptions& o) {
  if (o.cameras < 1 || o.cameras > 4) throw ConfigError(fmt::format("--cameras {} must be in 1..4", o.cameras));
  if (!(o.duration_s >= 2.0 && o.duration_s <= 600.0)) throw ConfigError("--duration must be in [2, 600] s");
  if (!(o.fps > 0.0 && o.fps <= 120.0)) throw ConfigError("--fps must be in (0, 120]");
  if (o.width % 2 != 0 || o.width < 16 || o.height < 16 || o.width > 4096 || o.height > 4096) {
    throw ConfigError("--width/--height must be within 16..4096 px, width even");
  }
  const task::Task task = task::load_task(o.task);
  CameraBenchResult r;
  r.cameras = o.cameras;
  r.width = o.width;
  r.height = o.height;
  r.target_fps = o.fps;
  r.quality = o.quality;
  micro(o, task, r);
  if (!o.self_exe.empty()) end_to_end(o, task, r);
  return r;
}

std::vector<std::string> render_preview(const PreviewOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("render: --out DIR is required");
  if (o.width % 2 != 0 || o.width < 16 || o.height < 16) throw ConfigError("render: bad image size");
  const task::Task task = task::load_task(o.task);
  const SceneGeometry g = scene_geometry(task);
  robot_model::RobotModel arm(robot_model::panda_description());
  robot_model::ModelData d;
  SceneModel scene(g, arm);
  Renderer r(Intrinsics::centred(o.width, o.height, 600.0 * o.width / 640.0), scene.max_vertices());
  std::vector<std::string> written;
  for (double h_mm : o.heights_mm) {
    Eigen::Isometry3d H_T_EE(Eigen::Translation3d(0.0, 0.0, 1e-3 * h_mm));
    H_T_EE.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    robot_model::Vector7 q;
    if (!arm.inverse_kinematics(task.O_T_H * H_T_EE * g.F_T_EE().inverse(), robot_model::panda_ready_q(), q, d)) {
      throw ConfigError(fmt::format("render: no joint configuration puts the peg {} mm above the hole", h_mm));
    }
    const ArmPose pose = arm_pose(arm, q, d);
    for (int c = 0; c < 2; ++c) {
      CameraPlacement p;
      p.azimuth = kAzimuthsDeg[c] * std::numbers::pi / 180.0;
      scene.render(r, place_camera(g.O_T_H, p), pose);
      const std::string path = fmt::format("{}/{}_{:+.0f}mm.png", o.out_dir, kNames[c], h_mm);
      write_png(path, r.image());
      written.push_back(path);
    }
  }
  return written;
}

std::string to_json(const CameraBenchResult& r) {
  const nlohmann::ordered_json j = {{"cameras", r.cameras},
                                    {"width", r.width},
                                    {"height", r.height},
                                    {"target_fps", r.target_fps},
                                    {"quality", r.quality},
                                    {"render_ms_per_frame", r.render_ms_mean},
                                    {"render_ms_p99", r.render_ms_p99},
                                    {"encode_ms_per_frame", r.encode_ms_mean},
                                    {"encode_ms_p99", r.encode_ms_p99},
                                    {"jpeg_bytes_mean", r.jpeg_bytes_mean},
                                    {"end_to_end", r.end_to_end},
                                    {"sustained_fps", r.sustained_fps},
                                    {"sustained_fps_min", r.sustained_fps_min},
                                    {"publisher_fps_min", r.publisher_fps_min},
                                    {"latency_ms_p50", r.latency_ms_p50},
                                    {"latency_ms_p99", r.latency_ms_p99},
                                    {"received", r.received},
                                    {"late", r.late},
                                    {"missed", r.missed},
                                    {"publisher_cpu_percent_of_one_core", r.cpu_percent},
                                    {"note", r.note}};  // the receiver's output, quotes and all
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace sa::camera_relay
