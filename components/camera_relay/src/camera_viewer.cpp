#include "sa/camera_relay/camera_viewer.hpp"

#include <chrono>
#include <cstdio>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sa/dds/topic_registry.hpp"

namespace sa::camera_relay {

struct CameraReceiver::Cam {
  std::string name;
  dds::Reader<foxglove_CompressedImage> image;
  dds::Reader<sa_msg_CameraFrameInfo> info;
  FrameMonitor monitor;
  ReceivedFrame latest;
  int width = 0, height = 0;
  std::unique_ptr<JpegEncoder> encoder;  // raw frames only
  JpegDecoder header_reader;              // JPEG frames: the size even before any frame info
  Cam(std::string n, dds::Reader<foxglove_CompressedImage> i, dds::Reader<sa_msg_CameraFrameInfo> f, double late_s)
      : name(std::move(n)), image(std::move(i)), info(std::move(f)), monitor(late_s) {}
};

CameraReceiver::CameraReceiver(dds::Participant& participant, const Clock& clock, ReceiverOptions options)
    : participant_(participant), clock_(clock), options_(options) {}

CameraReceiver::~CameraReceiver() { stop(); }

void CameraReceiver::add_camera(const std::string& name) {
  add_camera(name, dds::Reader<foxglove_CompressedImage>(participant_, dds::topics::camera_image(name)),
             dds::Reader<sa_msg_CameraFrameInfo>(participant_, dds::topics::camera_frame_info(name)));
}

void CameraReceiver::add_camera(const std::string& name, dds::Reader<foxglove_CompressedImage> image,
                                dds::Reader<sa_msg_CameraFrameInfo> info) {
  std::lock_guard lock(mutex_);
  names_.push_back(name);
  cams_.push_back(std::make_unique<Cam>(name, std::move(image), std::move(info), options_.late_s));
}

size_t CameraReceiver::index_of(const std::string& camera) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == camera) return i;
  }
  return std::string::npos;
}

void CameraReceiver::start() {
  if (running_) return;
  waitset_ = std::make_unique<dds::WaitSet>(participant_);
  for (auto& c : cams_) {
    waitset_->attach_data(c->image.handle());
    waitset_->attach_data(c->info.handle());
  }
  running_ = true;
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void CameraReceiver::stop() noexcept {
  if (!running_) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  waitset_->trigger();
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

void CameraReceiver::run() noexcept {
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    waitset_->wait(100 * kNsPerMs);
    poll();
  }
}

int CameraReceiver::poll() noexcept {
  int n = 0;
  for (auto& c : cams_) {
    n += take(*c);
    if (options_.take_delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(options_.take_delay_ms));
  }
  return n;
}

int CameraReceiver::take(Cam& c) noexcept {
  c.info.take_each([&](const sa_msg_CameraFrameInfo& s, const dds_sample_info_t&) {
    const int64_t now = clock_.now_ns();
    std::lock_guard lock(mutex_);
    c.monitor.on_info(s.header.seq, now);
    c.width = static_cast<int>(s.width);
    c.height = static_cast<int>(s.height);
  });
  const int taken = c.image.take_each([&](const foxglove_CompressedImage& s, const dds_sample_info_t&) {
    const int64_t now = clock_.now_ns();
    const int64_t stamp = static_cast<int64_t>(s.timestamp.sec) * kNsPerSec + s.timestamp.nsec;
    std::lock_guard lock(mutex_);
    c.monitor.on_image(stamp, now, s.data._length);
    ReceivedFrame& f = c.latest;
    ++f.number;
    f.capture_ns = stamp;
    f.receive_ns = now;
    f.width = c.width;
    f.height = c.height;
    if (!options_.keep_frames) return;
    try {
      f.format = s.format != nullptr ? s.format : "";
      f.data.assign(s.data._buffer, s.data._buffer + s.data._length);
      if (f.format == "raw_rgb8") {
        const size_t need = static_cast<size_t>(c.width) * static_cast<size_t>(c.height) * 3;
        f.jpeg.clear();
        if (c.width > 0 && need == f.data.size()) {
          if (!c.encoder) c.encoder = std::make_unique<JpegEncoder>(85, c.width, c.height);
          std::span<const uint8_t> out;
          if (c.encoder->encode_rgb(f.data.data(), c.width, c.height, out)) f.jpeg.assign(out.begin(), out.end());
        }
      } else {
        f.jpeg = f.data;
        int w = 0, h = 0;
        if (f.width == 0 && c.header_reader.header(f.data.data(), f.data.size(), w, h)) {
          f.width = w;
          f.height = h;
        }
      }
    } catch (...) {
      // Out of memory: keep the statistics, drop this frame's copy.
    }
  });
  if (taken > 0) cv_.notify_all();
  return taken;
}

bool CameraReceiver::stopped() const {
  std::lock_guard lock(mutex_);
  return stopping_;
}

bool CameraReceiver::latest(const std::string& camera, ReceivedFrame& out) const {
  const size_t i = index_of(camera);
  if (i == std::string::npos) return false;
  std::lock_guard lock(mutex_);
  if (cams_[i]->latest.number == 0) return false;
  out = cams_[i]->latest;
  return true;
}

bool CameraReceiver::wait_frames(double timeout_s) const {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
    for (const auto& c : cams_) {
      if (c->latest.number == 0) return false;
    }
    return true;
  });
}

uint64_t CameraReceiver::wait_newer(size_t index, uint64_t after, double timeout_s, ReceivedFrame* out) const {
  if (index >= cams_.size()) return 0;
  std::unique_lock lock(mutex_);
  const Cam& c = *cams_[index];
  if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return stopping_ || c.latest.number > after; }) ||
      stopping_) {
    return 0;
  }
  if (out != nullptr) *out = c.latest;
  return c.latest.number;
}

std::vector<CameraStats> CameraReceiver::stats() const {
  std::vector<CameraStats> out;
  const int64_t now = clock_.now_ns();
  std::lock_guard lock(mutex_);
  for (const auto& c : cams_) {
    CameraStats s;
    s.camera = c->name;
    s.fps = c->monitor.fps(now);
    s.publisher_fps = c->monitor.publisher_fps();
    s.received = c->monitor.received();
    s.late = c->monitor.late();
    s.missed = c->monitor.missed();
    s.latency_ms_p50 = c->monitor.latency_ms_p50();
    s.latency_ms_p99 = c->monitor.latency_ms_p99();
    s.latency_ms_max = c->monitor.latency_ms_max();
    s.latency_ms_last = c->monitor.latency_ms_last();
    s.width = c->width;
    s.height = c->height;
    s.bytes = c->monitor.bytes();
    out.push_back(s);
  }
  return out;
}

void CameraReceiver::reset_stats() noexcept {
  std::lock_guard lock(mutex_);
  for (auto& c : cams_) c->monitor.reset();
}

namespace {

nlohmann::ordered_json camera_json(const CameraStats& c) {
  return {{"camera", c.camera},
          {"fps", c.fps},
          {"publisher_fps", c.publisher_fps},
          {"sustained_fps", c.sustained_fps},
          {"received", c.received},
          {"late", c.late},
          {"missed", c.missed},
          {"latency_ms_p50", c.latency_ms_p50},
          {"latency_ms_p99", c.latency_ms_p99},
          {"latency_ms_max", c.latency_ms_max},
          {"latency_ms_last", c.latency_ms_last},
          {"width", c.width},
          {"height", c.height},
          {"bytes", c.bytes}};
}

std::string dump(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

StreamMeasurement measure_streams(dds::Participant& participant, const std::vector<std::string>& cameras,
                                  double wait_s, double duration_s, const ReceiverOptions& options) {
  WallClock clock;
  CameraReceiver rx(participant, clock, options);
  for (const auto& c : cameras) rx.add_camera(c);
  rx.start();
  StreamMeasurement m;
  m.all_seen = rx.wait_frames(wait_s);
  rx.reset_stats();
  const int64_t t0 = monotonic_now_ns();
  std::this_thread::sleep_for(std::chrono::duration<double>(duration_s));
  m.duration_s = ns_to_s(monotonic_now_ns() - t0);
  m.cameras = rx.stats();
  rx.stop();
  for (auto& c : m.cameras) c.sustained_fps = static_cast<double>(c.received) / m.duration_s;
  return m;
}

std::string to_json(const StreamMeasurement& m) {
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  for (const auto& c : m.cameras) cams.push_back(camera_json(c));
  return dump({{"duration_s", m.duration_s}, {"all_seen", m.all_seen}, {"cameras", cams}});
}

std::string CameraReceiver::stats_json() const {
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  for (const auto& c : stats()) cams.push_back(camera_json(c));
  return dump({{"cameras", cams}});
}

// ---- viewer ------------------------------------------------------------------------------

CameraViewer::CameraViewer(CameraReceiver& receiver, const ViewerOptions& options) : receiver_(receiver) {
  HttpLimits limits;
  limits.max_clients = options.max_clients;
  server_ = std::make_unique<HttpServer>(options.bind_address, options.port,
                                         [this](const HttpRequest& r, HttpConnection& c) { handle(r, c); }, limits);
}

CameraViewer::~CameraViewer() { stop(); }

void CameraViewer::stop() noexcept {
  if (server_) server_->stop();
}

std::string CameraViewer::url() const { return fmt::format("http://{}:{}/", server_->address(), server_->port()); }

std::string CameraViewer::index_html(const std::vector<std::string>& cameras) {
  std::string panes;
  for (const auto& c : cameras) {
    panes += fmt::format(
        "<div class=\"cam\"><img id=\"img-{0}\" src=\"/stream/{0}\" alt=\"camera {0}\">"
        "<div class=\"overlay\" id=\"ov-{0}\">{0}: waiting for frames</div></div>\n",
        c);
  }
  return std::string(R"(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>SharedAssembly cameras</title>
<style>
body { margin: 0; background: #202225; color: #eee; font: 14px monospace; }
#row { display: flex; flex-wrap: nowrap; gap: 4px; padding: 4px; }
.cam { position: relative; flex: 1 1 0; min-width: 0; overflow: hidden; }
.cam img { width: 100%; display: block; background: #000; }
.overlay { position: absolute; left: 6px; top: 6px; padding: 2px 6px; background: rgba(0,0,0,0.6);
           color: #7f7; white-space: pre; }
</style></head><body>
<div id="row">
)") + panes +
         R"(</div>
<script>
function show(s) {
  for (const c of s.cameras) {
    const ov = document.getElementById('ov-' + c.camera);
    if (!ov) continue;
    ov.textContent = c.camera + '  ' + c.fps.toFixed(1) + ' fps  latency ' + c.latency_ms_last.toFixed(1) + ' ms\n' +
      'p50 ' + c.latency_ms_p50.toFixed(1) + '  p99 ' + c.latency_ms_p99.toFixed(1) + ' ms  ' +
      c.width + 'x' + c.height + '  late ' + c.late + '  missed ' + c.missed;
  }
}
function poll() { fetch('/stats').then(r => r.json()).then(show).catch(() => {}); }
poll();
setInterval(poll, 500);
</script>
</body></html>
)";
}

void CameraViewer::handle(const HttpRequest& req, HttpConnection& conn) {
  const std::string& path = req.path;
  if (path == "/" || path == "/index.html") {
    conn.respond(200, "text/html; charset=utf-8", index_html(receiver_.cameras()));
    return;
  }
  if (path == "/stats") {
    conn.respond(200, "application/json", receiver_.stats_json());
    return;
  }
  const auto camera_of = [&](std::string_view prefix) -> std::string {
    return path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0 ? path.substr(prefix.size())
                                                                                      : std::string();
  };
  if (std::string cam = camera_of("/frame/"); !cam.empty()) {
    if (cam.size() > 4 && cam.compare(cam.size() - 4, 4, ".jpg") == 0) cam.resize(cam.size() - 4);
    ReceivedFrame f;
    if (receiver_.index_of(cam) == std::string::npos) {
      conn.respond(404, "text/plain", "unknown camera '" + cam + "'\n");
    } else if (!receiver_.latest(cam, f) || f.jpeg.empty()) {
      conn.respond(503, "text/plain", "no frame from camera '" + cam + "' yet\n");
    } else {
      conn.respond(200, "image/jpeg", std::string_view(reinterpret_cast<const char*>(f.jpeg.data()), f.jpeg.size()));
    }
    return;
  }
  if (std::string cam = camera_of("/stream/"); !cam.empty()) {
    const size_t index = receiver_.index_of(cam);
    if (index == std::string::npos) {
      conn.respond(404, "text/plain", "unknown camera '" + cam + "'\n");
      return;
    }
    if (!conn.send("HTTP/1.1 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=saframe\r\n"
                   "Cache-Control: no-store\r\nConnection: close\r\n\r\n") ||
        req.method == "HEAD") {
      return;
    }
    ReceivedFrame f;  // reused: copies into its buffers do not allocate once they are large enough
    uint64_t last = 0;
    while (conn.open() && !conn.peer_closed()) {
      const uint64_t n = receiver_.wait_newer(index, last, 0.2, &f);
      if (n == 0) {
        if (receiver_.stopped()) break;
        continue;
      }
      last = n;
      if (f.jpeg.empty()) continue;
      char head[128];
      const int len = std::snprintf(head, sizeof(head), "--saframe\r\nContent-Type: image/jpeg\r\nContent-Length: %zu\r\n\r\n",
                                    f.jpeg.size());
      if (!conn.send(head, static_cast<size_t>(len)) || !conn.send(f.jpeg.data(), f.jpeg.size()) || !conn.send("\r\n")) {
        break;
      }
    }
    return;
  }
  conn.respond(404, "text/plain", "not found: " + path + "\n");
}

}  // namespace sa::camera_relay
