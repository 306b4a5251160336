#include "sa/bench/record.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recorder.hpp"
#include "sa/mcap/reader.hpp"

namespace sa::logger {
namespace {

namespace fs = std::filesystem;

void sleep_until(int64_t mono_ns) {
  timespec ts{static_cast<time_t>(mono_ns / kNsPerSec), static_cast<long>(mono_ns % kNsPerSec)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

void fill_random(std::vector<uint8_t>& b, std::mt19937& rng) {
  uint64_t x = (static_cast<uint64_t>(rng()) << 32) | rng() | 1;
  for (size_t i = 0; i + 8 <= b.size(); i += 8) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    std::memcpy(&b[i], &x, 8);
  }
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// One writer per 1 kHz control topic, publishing a zero sample of its type with the header filled.
class AnyControlWriter {
 public:
  AnyControlWriter(dds::Participant& p, const dds::TopicInfo& info) : desc_(info.descriptor) {
    auto qos = dds::make_qos(info.qos, dds::QosOptions{});
    const dds_entity_t w = dds_create_writer(p.handle(), p.topic(info, std::string(info.pattern)), qos.get(), nullptr);
    dds::check(w, "dds_create_writer(" + std::string(info.pattern) + ")");
    writer_ = dds::Entity(w);
    sample_.assign(desc_->m_size + 16, std::byte{0});
  }
  // Every project sample starts with sa_msg_SampleHeader; the rest stays zero (valid for every
  // control type: enums 0, booleans false, bounded strings empty).
  void publish(int64_t stamp, const char* source) noexcept {
    auto* h = reinterpret_cast<sa_msg_SampleHeader*>(sample_.data());
    copy_string(h->source, source);
    h->seq = ++seq_;
    h->stamp_ns = stamp;
    if (dds_write(writer_.get(), sample_.data()) >= 0) ++written_;
  }
  uint32_t matched() const {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_.get(), &st);
    return st.current_count;
  }
  uint64_t written() const { return written_; }

 private:
  const dds_topic_descriptor_t* desc_;
  dds::Entity writer_;
  std::vector<std::byte> sample_;
  uint64_t seq_ = 0, written_ = 0;
};

// The child: publishes the load, then writes its count to `fd`.
[[noreturn]] void publisher_main(const RecordBenchOptions& o, uint32_t domain, int fd) {
  uint64_t published = 0;
  try {
    dds::Participant p(dds::default_domain_config(domain));
    std::vector<std::unique_ptr<AnyControlWriter>> control;
    for (const auto& info : dds::all_topics()) {
      // Plain (sequence-free) 1 kHz control topics: a zeroed sample is a valid sample.
      if (info.qos != dds::QosProfile::control || info.is_template()) continue;
      control.push_back(std::make_unique<AnyControlWriter>(p, info));
    }
    struct Cam {
      dds::Writer<foxglove_CompressedImage> image;
      dds::Writer<sa_msg_CameraFrameInfo> info;
      std::string name;
    };
    std::vector<Cam> cams;
    for (int c = 0; c < o.cameras; ++c) {
      const std::string name = "bench" + std::to_string(c);
      cams.push_back(Cam{dds::Writer<foxglove_CompressedImage>(p, dds::topics::camera_image(name)),
                         dds::Writer<sa_msg_CameraFrameInfo>(p, dds::topics::camera_frame_info(name), {}, name),
                         name});
    }
    std::vector<uint8_t> jpeg(o.image_bytes);
    std::mt19937 rng(7);
    // Wait (bounded) until the recorder's readers match every writer.
    const int64_t give_up = monotonic_now_ns() + 20 * kNsPerSec;
    for (;;) {
      bool all = true;
      for (const auto& w : control) all = all && w->matched() > 0;
      for (const auto& c : cams) all = all && c.image.matched_readers() > 0 && c.info.matched_readers() > 0;
      if (all || monotonic_now_ns() > give_up) break;
      sleep_until(monotonic_now_ns() + 10 * kNsPerMs);
    }
    sleep_until(monotonic_now_ns() + 200 * kNsPerMs);  // let the matches settle on both sides
    const int64_t period = static_cast<int64_t>(1e9 / o.control_hz);
    const int64_t cam_period = static_cast<int64_t>(1e9 / o.camera_fps);
    const int64_t t0 = monotonic_now_ns();
    const int64_t end = t0 + s_to_ns(o.duration_s);
    int64_t next = t0, next_cam = t0;
    while (next < end) {
      sleep_until(next);
      const int64_t stamp = wall_now_ns();
      for (auto& w : control) w->publish(stamp, "bench");
      if (next >= next_cam) {
        next_cam += cam_period;
        for (auto& c : cams) {
          foxglove_CompressedImage img{};
          img.timestamp.sec = static_cast<uint32_t>(stamp / kNsPerSec);
          img.timestamp.nsec = static_cast<uint32_t>(stamp % kNsPerSec);
          img.frame_id = c.name.data();
          img.format = const_cast<char*>("jpeg");
          // Every frame different, like real JPEGs (a repeated frame would compress away).
          fill_random(jpeg, rng);
          img.data._buffer = jpeg.data();
          img.data._length = static_cast<uint32_t>(jpeg.size());
          img.data._maximum = img.data._length;
          img.data._release = false;
          if (c.image.write(img)) ++published;
          sa_msg_CameraFrameInfo fi{};
          copy_string(fi.camera, c.name);
          fi.width = 640;
          fi.height = 480;
          copy_string(fi.format, "jpeg");
          fi.encoded_bytes = img.data._length;
          if (c.info.publish(fi, stamp)) ++published;
        }
      }
      next += period;
    }
    for (const auto& w : control) published += w->written();
    // Keep the writers alive a moment so that the last samples are delivered.
    sleep_until(monotonic_now_ns() + 300 * kNsPerMs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench publisher: %s\n", e.what());
    published = 0;
  }
  const ssize_t n = write(fd, &published, sizeof published);
  (void)n;
  _exit(0);
}

// The writer thread alone: messages pushed as fast as it accepts them (queue blocks).
void capacity(const RecordBenchOptions& o, const fs::path& file, int control_topics, RecordBenchResult& r) {
  RecordingWriter w;
  RecordingOptions ro;
  ro.out = file;
  ro.compression = o.compression;
  ro.zstd_level = o.zstd_level;
  ro.block_when_full = true;
  ro.queue_bytes = size_t{256} << 20;
  ro.schema_text = "module sa { module msg { @final struct Bench { double x[28]; }; }; };";
  w.open(ro);
  std::vector<uint16_t> ids;
  for (int i = 0; i < control_topics; ++i) ids.push_back(w.add_stream({"bench/control" + std::to_string(i), "sa::msg::Bench", {}}));
  const uint16_t img = w.add_stream({"bench/image", "sa::msg::Bench", {}});
  std::vector<std::byte> msg(256);
  std::mt19937 rng(3);
  for (auto& b : msg) b = static_cast<std::byte>(rng() & 0x0f);  // telemetry compresses somewhat
  // A pool of distinct random frames larger than the compressor's window.
  std::vector<std::vector<std::byte>> images(32);
  for (auto& im : images) {
    std::vector<uint8_t> u(o.image_bytes);
    fill_random(u, rng);
    im.assign(reinterpret_cast<const std::byte*>(u.data()), reinterpret_cast<const std::byte*>(u.data()) + u.size());
  }
  size_t next_image = 0;
  const int64_t t0 = monotonic_now_ns();
  const int64_t end = t0 + s_to_ns(o.capacity_s);
  uint64_t n = 0, bytes = 0, tick = 0;
  // Same mix as the load: per 1 ms tick one message per control topic, images at camera_fps.
  const uint64_t ticks_per_frame = static_cast<uint64_t>(o.control_hz / o.camera_fps);
  while (monotonic_now_ns() < end) {
    for (int k = 0; k < 100; ++k, ++tick) {
      for (uint16_t id : ids) {
        msg[8] = static_cast<std::byte>(tick);
        w.write_message(id, static_cast<uint32_t>(tick), tick * 1'000'000, tick * 1'000'000, msg);
        ++n;
        bytes += msg.size();
      }
      if (ticks_per_frame > 0 && tick % ticks_per_frame == 0) {
        for (int c = 0; c < o.cameras; ++c) {
          const auto& image = images[next_image++ % images.size()];
          w.write_message(img, static_cast<uint32_t>(tick), tick * 1'000'000, tick * 1'000'000, image);
          ++n;
          bytes += image.size();
        }
      }
    }
    w.handoff();
  }
  w.close();
  const double s = static_cast<double>(monotonic_now_ns() - t0) * 1e-9;  // includes draining
  r.capacity_messages_per_s = static_cast<double>(n) / s;
  r.capacity_mb_per_s = static_cast<double>(bytes) / s / 1e6;
  std::error_code ec;
  fs::remove(file, ec);
}

}  // namespace

RecordBenchResult run_record_bench(const RecordBenchOptions& o) {
  RecordBenchResult r;
  r.duration_s = o.duration_s;
  r.compression = std::string(mcap::compression_name(o.compression));
  if (r.compression.empty()) r.compression = "none";
  for (const auto& info : dds::all_topics()) {
    if (info.qos == dds::QosProfile::control && !info.is_template()) ++r.control_topics;
  }
  const uint32_t domain = o.domain != 0 ? o.domain : 100 + static_cast<uint32_t>(getpid() % 100);
  fs::path dir = o.dir.empty() ? fs::temp_directory_path() / ("sa_bench_record_" + std::to_string(getpid())) : fs::path(o.dir);
  fs::create_directories(dir);
  const fs::path file = dir / "bench.mcap";
  r.file = file.string();

  int fds[2];
  if (pipe(fds) != 0) {
    r.error = "pipe() failed";
    return r;
  }
  // Fork before this process touches DDS.
  const pid_t child = fork();
  if (child < 0) {
    r.error = "fork() failed";
    return r;
  }
  if (child == 0) {
    close(fds[0]);
    publisher_main(o, domain, fds[1]);
  }
  close(fds[1]);
  try {
    dds::Participant p(dds::default_domain_config(domain));
    WallClock clock;
    RecorderOptions ro;
    ro.name = "bench_logger";
    ro.recording.out = file;
    ro.recording.compression = o.compression;
    ro.recording.zstd_level = o.zstd_level;
    ro.topics = {"sa/camera/**"};
    for (const auto& info : dds::all_topics()) {
      if (info.qos == dds::QosProfile::control && !info.is_template()) ro.topics.emplace_back(info.pattern);
    }
    ro.cameras.clear();
    for (int c = 0; c < o.cameras; ++c) ro.cameras.push_back("bench" + std::to_string(c));
    ro.discover = false;
    ro.episodes = EpisodeMode::off;
    ro.publish_events = false;
    Recorder rec(p, clock, ro);
    rec.start(clock.now_ns());
    const double cpu0 = cpu_seconds();
    const int64_t t0 = monotonic_now_ns();
    const int64_t period = static_cast<int64_t>(1e9 / o.poll_hz);
    int64_t next = t0;
    int status = 0;
    for (;;) {
      rec.poll();
      if (waitpid(child, &status, WNOHANG) == child) break;
      next += period;
      const int64_t now = monotonic_now_ns();
      if (next < now) next = now;
      sleep_until(next);
    }
    rec.poll();
    const RecorderStats s = rec.stats();
    rec.finish();
    const double wall = static_cast<double>(monotonic_now_ns() - t0) * 1e-9;
    r.cpu_percent = 100.0 * (cpu_seconds() - cpu0) / wall;
    uint64_t published = 0;
    if (read(fds[0], &published, sizeof published) != static_cast<ssize_t>(sizeof published)) published = 0;
    r.published = published;
    r.received = s.received;
    r.lost_recorder = s.lost;
    r.dropped = s.dropped;
    r.peak_queue_mb = static_cast<double>(rec.stats().writer.peak_queued_bytes) / 1e6;
    uint64_t bytes = 0;
    {
      mcap::Reader reader(file);
      reader.read_messages({}, [&](const mcap::MessageView& m) {
        ++r.recorded;
        bytes += m.data.size();
        return true;
      });
    }
    r.lost = r.published > r.recorded ? r.published - r.recorded : 0;
    r.messages_per_s = static_cast<double>(r.recorded) / o.duration_s;
    r.mb_per_s = static_cast<double>(bytes) / o.duration_s / 1e6;
    r.file_mb = static_cast<double>(fs::file_size(file)) / 1e6;
    if (published == 0) r.error = "the publisher process reported nothing (see its error above)";
  } catch (const std::exception& e) {
    r.error = e.what();
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
  }
  close(fds[0]);
  if (o.capacity_s > 0) {
    try {
      capacity(o, dir / "capacity.mcap", r.control_topics, r);
    } catch (const std::exception& e) {
      r.error += (r.error.empty() ? "" : "; ") + std::string("capacity: ") + e.what();
    }
  }
  if (!o.keep_file) {
    std::error_code ec;
    fs::remove(file, ec);
    if (o.dir.empty()) fs::remove_all(dir, ec);
  }
  return r;
}

std::string to_json(const RecordBenchResult& r, const RecordBenchOptions& o) {
  const bool pass = r.error.empty() && r.lost == 0 && r.lost_recorder == 0 && r.dropped == 0;
  const nlohmann::ordered_json j = {{"duration_s", r.duration_s},
                                    {"control_topics", r.control_topics},
                                    {"control_hz", o.control_hz},
                                    {"cameras", o.cameras},
                                    {"camera_fps", o.camera_fps},
                                    {"image_bytes", o.image_bytes},
                                    {"compression", r.compression},
                                    {"zstd_level", o.zstd_level},
                                    {"published", r.published},
                                    {"received", r.received},
                                    {"recorded", r.recorded},
                                    {"lost", r.lost},
                                    {"lost_recorder", r.lost_recorder},
                                    {"dropped", r.dropped},
                                    {"messages_per_s", r.messages_per_s},
                                    {"mb_per_s", r.mb_per_s},
                                    {"file_mb", r.file_mb},
                                    {"cpu_percent", r.cpu_percent},
                                    {"peak_queue_mb", r.peak_queue_mb},
                                    {"capacity_messages_per_s", r.capacity_messages_per_s},
                                    {"capacity_mb_per_s", r.capacity_mb_per_s},
                                    {"target_lost", 0},
                                    {"pass", pass},
                                    {"error", r.error}};  // free text (an exception's message): escaped
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace sa::logger
