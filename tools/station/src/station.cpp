#include "sa/station/station.hpp"

#include <civetweb.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/common/error.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/paths.hpp"
#include "sa/common/time.hpp"
#include "sa/dds/participant.hpp"
#include "sa/dds/task_message.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/exporter/export_hdf5.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/task/task.hpp"
#include "sa/station/latency.hpp"

extern "C" char** environ;

namespace sa::station {

std::string_view station_html();  // generated from web/station.html

namespace {

std::string timestamp() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

// Text for the page: nlohmann escapes it; names from DDS may hold any bytes.
std::string dump_json(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

// Rounded for the display (and a short message): the page shows these figures, nothing computes with them.
double rounded(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::isfinite(x) ? std::round(x * scale) / scale : 0.0;
}

const char* phase_name(int p) {
  static const char* kNames[] = {"FREE", "SURFACE", "RIM", "INSERTING", "JAMMED", "INSERTED"};
  return p >= 0 && p < 6 ? kNames[p] : "?";
}

// Tag values go into "key=value" command arguments: no spaces or '='.
std::string tag_value(std::string v) {
  for (char& c : v) {
    if (c == ' ' || c == '=' || static_cast<unsigned char>(c) < 0x20) c = '_';
  }
  return v.substr(0, 40);
}

// The graph as a child process: `sa launch FILE --set ...`, its output to a log file.
class Graph {
 public:
  void start(const std::string& file, const std::map<std::string, std::string>& vars, const std::string& log) {
    std::vector<std::string> args{"sa", "launch", file};
    for (const auto& [k, v] : vars) {
      args.push_back("--set");
      args.push_back(k + "=" + v);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ < 0) throw RuntimeError(std::string("station: cannot start the graph: ") + std::strerror(errno));
    if (pid_ == 0) {
      // Only async-signal-safe calls until exec. The graph goes down with the station, also
      // when the station dies without cleaning up.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);
      const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int in = open("/dev/null", O_RDONLY);
      if (out < 0 || in < 0) _exit(127);
      dup2(out, 1);
      dup2(out, 2);
      dup2(in, 0);
      execve(exe.c_str(), argv.data(), environ);
      _exit(127);
    }
  }
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int st = 0;
    for (int i = 0; i < 300; ++i) {  // up to 15 s for a clean stop (the logger closes its file)
      if (waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      usleep(50'000);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &st, 0);
    pid_ = -1;
  }
  ~Graph() { stop(); }

 private:
  pid_t pid_ = -1;
};

class Station {
 public:
  explicit Station(StationOptions o) : o_(std::move(o)) {
    if (o_.deployment.empty()) o_.deployment = project_path("deployment/sim_station.yaml");
    if (o_.out_dir.empty()) o_.out_dir = project_path("runs/station-" + timestamp());
    std::filesystem::create_directories(o_.out_dir);
    tasks_ = task::list_tasks();
    task_ = o_.task;
    method_ = o_.method;
    const runtime::DeploymentSpec spec = runtime::load_deployment(o_.deployment, vars());
    participant_ = std::make_unique<dds::Participant>(dds::default_domain_config(spec.domain));
    dds::Participant& p = *participant_;
    receiver_ = std::make_unique<camera_relay::CameraReceiver>(p, clock_);
    receiver_->add_camera("left");
    receiver_->add_camera("right");
    receiver_->start();
    contact_in_ = dds::Reader<sa_msg_ContactState>(p, dds::topics::contact_state());
    autonomy_in_ = dds::Reader<sa_msg_AutonomyLevel>(p, dds::topics::autonomy_level());
    hand_in_ = dds::Reader<sa_msg_HandInputState>(p, dds::topics::hand_input_state());
    ee_in_ = dds::Reader<sa_msg_EePose>(p, dds::topics::follower_ee_pose());
    task_in_ = dds::Reader<sa_msg_TaskDescription>(p, dds::topics::task());
    events_in_ = dds::Reader<sa_msg_Event>(p, dds::topics::event());
    input_out_ = dds::Writer<sa_msg_DeviceInput>(p, dds::topics::device_input(), {}, "station");
    copy_string(input_.device, "keyboard");
    input_.clutch = true;
    command_out_ = dds::Writer<sa_msg_Command>(p, dds::topics::command(), {}, "station");
  }

  int run(runtime::StopToken& stop) {
    start_graph();
    start_server();
    const int64_t t0 = monotonic_now_ns();
    int64_t next_hud = 0, next_keepalive = 0;
    std::vector<uint64_t> sent(2, 0);
    while (!stop.requested()) {
      const int64_t now = monotonic_now_ns();
      if (o_.duration_s && ns_to_s(now - t0) >= *o_.duration_s) stop.request("duration reached");
      poll_dds();
      send_frames(sent);
      if (now >= next_hud) {
        broadcast_text(hud_json());
        next_hud = now + 50 * kNsPerMs;
      }
      if (now >= next_keepalive) {
        keep_input_alive();
        next_keepalive = now + 100 * kNsPerMs;
      }
      if (restart_requested_.exchange(false)) restart_graph();
      if (!graph_.running() && graph_state_ == "running") {
        graph_state_ = "stopped";
        spdlog::warn("station: the graph stopped (log: {})", graph_log_);
      }
      usleep(5'000);
    }
    spdlog::info("station: stopping ({})", stop.reason());
    if (ctx_) mg_stop(ctx_);
    ctx_ = nullptr;
    stop_graph();
    if (latency_.count() > 0) {
      spdlog::info("station: input-to-view latency median {:.0f} ms over {} presses", latency_.median_ms(),
                   latency_.count());
    }
    return 0;
  }

 private:
  std::map<std::string, std::string> vars() const {
    return {{"task", task_}, {"method", method_}, {"device", o_.device}, {"record", record_},
            {"recording", record_.empty() ? "false" : "true"}};
  }

  void start_graph() {
    ++run_index_;
    record_ = fmt::format("{}/{}-{}-{}.mcap", o_.out_dir, task_, method_, run_index_);
    graph_log_ = fmt::format("{}/graph-{}.log", o_.out_dir, run_index_);
    graph_.start(o_.deployment, vars(), graph_log_);
    graph_state_ = "running";
    spdlog::info("station: graph started: task {}, method {}, device {}; recording {}", task_, method_, o_.device,
                 record_);
  }

  void stop_graph() {
    graph_.stop();
    graph_state_ = "stopped";
    {
      std::lock_guard lock(mutex_);
      episode_ = "none";
    }
    if (!record_.empty() && std::filesystem::exists(record_)) {
      const std::string h5 = record_.substr(0, record_.size() - 5) + ".h5";
      try {
        // Only kept takes are demonstrations: a recording without one exports nothing.
        exporter::ExportOptions eo;
        eo.whole_if_no_episodes = false;
        const logger::RecordingSummary sum = logger::summarize_recording(record_);
        if (sum.episodes.empty()) {
          spdlog::info("station: {} has no kept episode: no HDF5 export", record_);
          return;
        }
        const auto rep = exporter::export_hdf5(record_, h5, eo);
        spdlog::info("station: exported {} episode(s) of {} to {}", rep.episodes.size(), record_, h5);
      } catch (const std::exception& e) {
        spdlog::warn("station: export of {}: {}", record_, e.what());
      }
    }
  }

  void restart_graph() {
    stop_graph();
    {
      std::lock_guard lock(mutex_);
      task_ = pending_task_;
      method_ = pending_method_;
    }
    start_graph();
  }

  // ---- DDS ---------------------------------------------------------------------------
  void poll_dds() {
    std::lock_guard lock(mutex_);
    sa_msg_TaskDescription t{};
    if (task_in_.take_latest(t) > 0) O_T_H_ = dds::hole_pose(t);
    contact_in_.take_latest(contact_);
    autonomy_in_.take_latest(autonomy_);
    hand_in_.take_latest(hand_);
    ee_in_.take_each([&](const sa_msg_EePose& e, const dds_sample_info_t&) {
      latency_.on_follower_velocity(Eigen::Vector3d(e.velocity[0], e.velocity[1], e.velocity[2]), e.header.stamp_ns);
      ee_ = e;
    });
    events_in_.take_each([&](const sa_msg_Event& e, const dds_sample_info_t&) {
      const std::string_view k(e.kind);
      if (k == "episode_start") episode_ = "open";
      if (k == "episode_health" || k == "episode_discarded") episode_ = "none";
      if (k.rfind("episode_", 0) == 0) last_episode_event_ = std::string(k) + " " + e.detail;
    });
  }

  void keep_input_alive() {
    std::lock_guard lock(mutex_);
    if (clients_.empty() || o_.device != "keyboard") return;
    input_out_.publish(input_, clock_.now_ns());
  }

  // ---- page I/O ----------------------------------------------------------------------
  void start_server() {
    mg_init_library(MG_FEATURES_WEBSOCKET);
    const std::string ports = o_.bind + ":" + std::to_string(o_.port);
    const char* options[] = {"listening_ports", ports.c_str(), "num_threads", "6", nullptr};
    mg_callbacks cb{};
    ctx_ = mg_start(&cb, this, options);
    if (ctx_ == nullptr) throw RuntimeError("station: cannot listen on " + ports + " (port in use? --port)");
    mg_set_request_handler(ctx_, "/state", &Station::on_state, this);
    mg_set_request_handler(ctx_, "/$", &Station::on_page, this);
    mg_set_websocket_handler(ctx_, "/ws", nullptr, &Station::on_ws_ready, &Station::on_ws_data, &Station::on_ws_close,
                             this);
    mg_server_port sp[4];
    const int n = mg_get_server_ports(ctx_, 4, sp);
    const int port = n > 0 ? sp[0].port : o_.port;
    url_ = fmt::format("http://{}:{}/", o_.bind == "0.0.0.0" ? "127.0.0.1" : o_.bind, port);
    std::printf("station: %s  (device %s; recordings in %s)\n", url_.c_str(), o_.device.c_str(), o_.out_dir.c_str());
    std::fflush(stdout);
    if (!o_.ready_file.empty()) std::ofstream(o_.ready_file) << url_ << "\n";
  }

  static int on_page(mg_connection* c, void*) {
    const std::string_view html = station_html();
    mg_send_http_ok(c, "text/html; charset=utf-8", static_cast<long long>(html.size()));
    mg_write(c, html.data(), html.size());
    return 200;
  }

  static int on_state(mg_connection* c, void* self) {
    const std::string js = static_cast<Station*>(self)->hud_json();
    mg_send_http_ok(c, "application/json", static_cast<long long>(js.size()));
    mg_write(c, js.data(), js.size());
    return 200;
  }

  static void on_ws_ready(mg_connection* c, void* self) {
    auto* s = static_cast<Station*>(self);
    std::string hello;
    {
      std::lock_guard lock(s->mutex_);
      s->clients_.insert(c);
      hello = dump_json({{"type", "hello"}, {"tasks", s->tasks_}, {"task", s->task_}, {"method", s->method_},
                         {"device", s->o_.device}});
    }
    std::lock_guard send(s->send_mutex_);
    mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, hello.data(), hello.size());
  }

  static void on_ws_close(const mg_connection* c, void* self) {
    auto* s = static_cast<Station*>(self);
    std::lock_guard send(s->send_mutex_);
    std::lock_guard lock(s->mutex_);
    s->clients_.erase(const_cast<mg_connection*>(c));
    if (s->clients_.empty()) {
      // The page went away: the hand holds where it is.
      s->input_ = sa_msg_DeviceInput{};
      copy_string(s->input_.device, "keyboard");
      s->input_.clutch = true;
    }
  }

  static int on_ws_data(mg_connection*, int bits, char* data, size_t len, void* self) {
    if ((bits & 0x0F) == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
    if ((bits & 0x0F) != MG_WEBSOCKET_OPCODE_TEXT) return 1;
    try {
      static_cast<Station*>(self)->handle(std::string_view(data, len));
    } catch (const std::exception& e) {
      spdlog::warn("station: message '{}': {}", std::string_view(data, std::min<size_t>(len, 80)), e.what());
    }
    return 1;
  }

  void handle(std::string_view msg) {
    const size_t sp = msg.find(' ');
    const std::string_view verb = msg.substr(0, sp);
    const std::string rest(sp == std::string_view::npos ? std::string_view() : msg.substr(sp + 1));
    if (verb == "input") return on_input(rest);
    if (verb == "episode") return on_episode(rest);
    if (verb == "config") {
      const KeyValues kv = parse_key_values(rest);
      std::lock_guard lock(mutex_);
      if (episode_ == "open") return;  // the page disables it; never cut a take short
      pending_task_ = kv.count("task") ? kv.at("task") : task_;
      pending_method_ = kv.count("method") ? kv.at("method") : method_;
      if (std::find(tasks_.begin(), tasks_.end(), pending_task_) == tasks_.end()) return;
      if (pending_method_ != "unilateral" && pending_method_ != "bilateral" && pending_method_ != "shared") return;
      restart_requested_ = true;
      return;
    }
    if (verb == "latency") {
      const KeyValues kv = parse_key_values(rest);
      const auto ms = kv_double(kv, "ms");
      std::lock_guard lock(mutex_);
      if (ms) {
        latency_.report(*ms);
        spdlog::info("station: input-to-view latency {:.0f} ms (median {:.0f} ms over {})", *ms, latency_.median_ms(),
                     latency_.count());
      }
    }
  }

  void on_input(const std::string& args) {
    const KeyValues kv = parse_key_values(args);
    sa_msg_DeviceInput in{};
    copy_string(in.device, "keyboard");
    if (kv.count("axes")) {
      std::string_view a = kv.at("axes");
      for (size_t i = 0; i < 6 && !a.empty(); ++i) {
        const size_t comma = a.find(',');
        in.axes[i] = std::clamp(std::stod(std::string(a.substr(0, comma))), -1.0, 1.0);
        a = comma == std::string_view::npos ? std::string_view() : a.substr(comma + 1);
      }
    }
    in.clutch = !kv.count("clutch") || kv.at("clutch") != "0";
    in.fine = kv.count("fine") && kv.at("fine") == "1";
    in.input_id = kv.count("id") ? std::stoull(kv.at("id")) : 0;
    std::lock_guard lock(mutex_);
    if (stopped_take_) {
      for (double& x : in.axes) x = 0.0;  // after "stop", the hand holds until keep/discard
    }
    input_ = in;
    const Eigen::Vector3d dir = O_T_H_.linear() * Eigen::Vector3d(in.axes[0], in.axes[1], in.axes[2]);
    latency_.on_input(in.input_id, in.clutch ? dir : Eigen::Vector3d::Zero(), clock_.now_ns());
    input_out_.publish(input_, clock_.now_ns());
  }

  void on_episode(const std::string& args) {
    const size_t sp = args.find(' ');
    const std::string action = args.substr(0, sp);
    const KeyValues kv = parse_key_values(sp == std::string::npos ? "" : args.substr(sp + 1));
    std::string logger_args;
    std::lock_guard lock(mutex_);
    if (action == "start") {
      logger_args = "start operator=human operator_name=" + tag_value(kv.count("operator_name") ? kv.at("operator_name") : "unnamed") +
                    " operator_id=" + tag_value(kv.count("operator_id") ? kv.at("operator_id") : "0") +
                    " participant=" + tag_value(kv.count("operator_id") ? kv.at("operator_id") : "0") +
                    " device=" + o_.device + " task=" + task_ + " method=" + method_;
      stopped_take_ = false;
    } else if (action == "stop") {
      stopped_take_ = true;
      for (double& x : input_.axes) x = 0.0;
      input_out_.publish(input_, clock_.now_ns());
      take_end_ns_ = clock_.now_ns();
      return;
    } else if (action == "keep") {
      const std::string outcome = kv.count("outcome") ? tag_value(kv.at("outcome")) : "unknown";
      logger_args = "stop outcome=" + outcome;
      if (take_end_ns_ > 0) logger_args += " take_end_ns=" + std::to_string(take_end_ns_);
      stopped_take_ = false;
      take_end_ns_ = 0;
    } else if (action == "discard") {
      logger_args = "discard";
      stopped_take_ = false;
      take_end_ns_ = 0;
    } else {
      return;
    }
    sa_msg_Command c{};
    copy_string(c.target, "logger");
    copy_string(c.verb, "episode");
    copy_string(c.args, logger_args);
    c.request_id = ++request_id_;
    command_out_.publish(c, clock_.now_ns());
    spdlog::info("station: episode {}", logger_args);
  }

  std::string hud_json() {
    std::lock_guard lock(mutex_);
    const Eigen::Vector3d ee_O(ee_.position[0], ee_.position[1], ee_.position[2]);
    const Eigen::Vector3d ee_H = O_T_H_.inverse() * ee_O;
    const Eigen::Vector3d fb_H = O_T_H_.linear().transpose() * Eigen::Vector3d(hand_.feedback_force[0], hand_.feedback_force[1], hand_.feedback_force[2]);
    nlohmann::json fps = nlohmann::json::array();
    for (const auto& st : receiver_->stats()) fps.push_back(rounded(st.fps, 1));
    return dump_json({{"type", "hud"},
                      {"graph", graph_state_},
                      {"task", task_},
                      {"method", method_},
                      {"device", o_.device},
                      {"device_ok", static_cast<bool>(hand_.device_ok)},
                      {"clutch", static_cast<bool>(hand_.clutch)},
                      {"phase", phase_name(static_cast<int>(contact_.phase))},
                      {"depth_mm", rounded(1e3 * contact_.depth, 2)},
                      {"lateral_n", rounded(contact_.lateral_force, 2)},
                      {"axial_n", rounded(contact_.axial_force, 2)},
                      {"eta", rounded(autonomy_.eta, 3)},
                      {"skill", std::string(autonomy_.skill)},
                      {"feedback_h", {rounded(fb_H.x(), 3), rounded(fb_H.y(), 3), rounded(fb_H.z(), 3)}},
                      {"feedback_n", rounded(fb_H.norm(), 3)},
                      {"ee_h_mm", {rounded(1e3 * ee_H.x(), 2), rounded(1e3 * ee_H.y(), 2), rounded(1e3 * ee_H.z(), 2)}},
                      {"episode", episode_},
                      {"take_stopped", stopped_take_},
                      {"episode_event", last_episode_event_},
                      {"latency_ms", rounded(latency_.last_ms(), 1)},
                      {"latency_median_ms", rounded(latency_.median_ms(), 1)},
                      {"latency_n", latency_.count()},
                      {"fps", std::move(fps)},
                      {"recording", record_}});
  }

  void broadcast_text(const std::string& s) {
    std::lock_guard send(send_mutex_);
    std::vector<mg_connection*> cs;
    {
      std::lock_guard lock(mutex_);
      cs.assign(clients_.begin(), clients_.end());
    }
    for (auto* c : cs) mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, s.data(), s.size());
  }

  void send_frames(std::vector<uint64_t>& sent) {
    for (size_t i = 0; i < 2; ++i) {
      camera_relay::ReceivedFrame f;
      if (!receiver_->latest(i == 0 ? "left" : "right", f) || f.number == sent[i] || f.jpeg.empty()) continue;
      sent[i] = f.number;
      uint64_t tag = 0;
      {
        std::lock_guard lock(mutex_);
        if (auto id = latency_.tag_frame(f.capture_ns)) tag = *id;
        if (clients_.empty()) continue;
      }
      std::string buf(17 + f.jpeg.size(), '\0');
      buf[0] = static_cast<char>(i);
      const int64_t cap = f.capture_ns;
      std::memcpy(buf.data() + 1, &cap, 8);
      std::memcpy(buf.data() + 9, &tag, 8);
      std::memcpy(buf.data() + 17, f.jpeg.data(), f.jpeg.size());
      std::lock_guard send(send_mutex_);
      std::vector<mg_connection*> cs;
      {
        std::lock_guard lock(mutex_);
        cs.assign(clients_.begin(), clients_.end());
      }
      for (auto* c : cs) mg_websocket_write(c, MG_WEBSOCKET_OPCODE_BINARY, buf.data(), buf.size());
    }
  }

  StationOptions o_;
  WallClock clock_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<camera_relay::CameraReceiver> receiver_;
  dds::Reader<sa_msg_ContactState> contact_in_;
  dds::Reader<sa_msg_AutonomyLevel> autonomy_in_;
  dds::Reader<sa_msg_HandInputState> hand_in_;
  dds::Reader<sa_msg_EePose> ee_in_;
  dds::Reader<sa_msg_TaskDescription> task_in_;
  dds::Reader<sa_msg_Event> events_in_;
  dds::Writer<sa_msg_DeviceInput> input_out_;
  dds::Writer<sa_msg_Command> command_out_;
  Graph graph_;
  std::string graph_state_ = "starting", graph_log_, record_;
  int run_index_ = 0;
  std::vector<std::string> tasks_;
  std::string task_, method_, pending_task_, pending_method_;
  std::atomic<bool> restart_requested_{false};
  mg_context* ctx_ = nullptr;
  std::string url_;
  std::mutex mutex_;       // state below and the client set
  std::mutex send_mutex_;  // one writer per connection at a time (taken before mutex_)
  std::set<mg_connection*> clients_;
  sa_msg_DeviceInput input_{};
  sa_msg_ContactState contact_{};
  sa_msg_AutonomyLevel autonomy_{};
  sa_msg_HandInputState hand_{};
  sa_msg_EePose ee_{};
  Eigen::Isometry3d O_T_H_ = Eigen::Isometry3d::Identity();
  std::string episode_ = "none", last_episode_event_;
  bool stopped_take_ = false;
  int64_t take_end_ns_ = 0;
  uint64_t request_id_ = 0;
  LatencyTracker latency_;
};

}  // namespace

int run_station(const StationOptions& options) {
  runtime::StopToken stop;
  runtime::install_stop_signals(stop);
  Station s(options);
  return s.run(stop);
}

}  // namespace sa::station
