#include "sa/logger/logger_node.hpp"

#include <cstdio>

#include "sa/logger/recorder.hpp"

namespace sa::logger {
namespace {

mcap::Compression compression_from(const std::string& s) {
  if (s == "zstd") return mcap::Compression::zstd;
  if (s == "lz4") return mcap::Compression::lz4;
  return mcap::Compression::none;
}

class LoggerNode final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    RecorderOptions o;
    o.name = ctx.name();
    const std::string out = p.get_string("out", "");
    o.topics = p.get_strings("topics", {});
    o.exclude = p.get_strings("exclude", {});
    o.cameras = p.get_strings("cameras", {"left", "right"});
    o.discover = p.get_bool("discover", true);
    o.recording.compression = compression_from(p.get_string("compression", "zstd", {"zstd", "lz4", "none"}));
    o.recording.zstd_level = static_cast<int>(p.get_int("zstd_level", 1, 1, 22));
    o.recording.chunk_size = static_cast<size_t>(p.get_int("chunk_kb", 1024, 16, 64 * 1024)) * 1024;
    o.recording.flush_period_s = p.get("flush_s", 1.0, 0.01, 60.0);
    o.recording.queue_bytes = static_cast<size_t>(p.get_int("queue_mb", 1024, 16, 64 * 1024)) << 20;
    const std::string overflow =
        p.get_string("overflow", ctx.lockstep() ? "block" : "drop", {"block", "drop"});
    o.recording.block_when_full = overflow == "block";
    o.episodes = episode_mode_from_string(p.get_string("episodes", "auto", {"auto", "commands", "off"}));
    o.rate_fraction = p.get("rate_fraction", 0.9, 0.01, 1.0);
    if (p.has("nominal_rates")) {
      const YAML::Node n = p.raw("nominal_rates");
      if (!n.IsMap()) throw ConfigError(p.where("nominal_rates") + ": nominal_rates must be a map {topic glob: Hz}");
      for (const auto& kv : n) {
        double hz = 0;
        try {
          hz = kv.second.as<double>();
        } catch (const YAML::Exception&) {
          throw ConfigError(p.where("nominal_rates") + ": nominal_rates['" + kv.first.as<std::string>() +
                            "'] must be a number of Hz");
        }
        if (hz < 0) throw ConfigError(p.where("nominal_rates") + ": rates must be >= 0 Hz");
        o.nominal_rates.emplace_back(kv.first.as<std::string>(), hz);
      }
    }
    live_ = p.get_bool("live", false);
    o.lockstep = ctx.lockstep();
    o.qos_overrides = overrides_of(ctx);
    if (out.empty()) {
      ctx.log().info("logger: no output file (params.out empty): idle");
      return;
    }
    o.recording.out = out;
    recorder_ = std::make_unique<Recorder>(ctx.participant(), ctx.clock(), std::move(o), ctx.logger());
    if (live_) {
      recorder_->on_episode = [](const std::string& line) {
        std::fprintf(stdout, "[logger] %s\n", line.c_str());
        std::fflush(stdout);
      };
    }
    ctx.log().info("logger: recording {} topics to {}", recorder_->stats().streams, out);
  }

  void activate() override {
    if (recorder_) recorder_->start(ctx_->clock().now_ns());
    next_live_ns_ = 0;
  }

  void step(const runtime::TickInfo& tick) noexcept override {
    if (!recorder_) return;
    recorder_->poll();
    if (live_ && monotonic_now_ns() >= next_live_ns_) {
      next_live_ns_ = monotonic_now_ns() + kNsPerSec;
      const RecorderStats s = recorder_->stats();
      std::fprintf(stdout, "[logger] %llu samples, %.1f MB, lost %llu, dropped %llu | %s\n",
                   static_cast<unsigned long long>(s.received), static_cast<double>(s.writer.file_bytes) / 1e6,
                   static_cast<unsigned long long>(s.lost), static_cast<unsigned long long>(s.dropped),
                   recorder_->status_detail().c_str());
      std::fflush(stdout);
    }
    (void)tick;
  }

  void deactivate() override {
    if (!recorder_) return;
    try {
      recorder_->finish();
    } catch (const std::exception& e) {
      ctx_->log().error("logger: {}", e.what());
    }
  }

  void report(runtime::StatusReport& r) const noexcept override {
    if (!recorder_) {
      r.detail("idle (no output file)");
      return;
    }
    try {
      const RecorderStats s = recorder_->stats();
      r.counter("received", static_cast<int64_t>(s.received));
      r.counter("written", static_cast<int64_t>(s.writer.messages_written + s.writer.messages_staged));
      r.counter("lost", static_cast<int64_t>(s.lost));
      r.counter("dropped", static_cast<int64_t>(s.dropped));
      r.counter("episodes", s.episodes);
      r.counter("episode_open", s.episode_open ? 1 : 0);
      r.counter("file_kb", static_cast<int64_t>(s.writer.file_bytes / 1024));
      r.counter("queue_kb", static_cast<int64_t>(s.writer.queued_bytes / 1024));
      for (const auto& st : recorder_->stream_stats()) {
        if (st.lost + st.dropped == 0) continue;
        std::string name = "lost " + (st.topic.rfind("sa/", 0) == 0 ? st.topic.substr(3) : st.topic);
        r.counter(name, static_cast<int64_t>(st.lost + st.dropped));
      }
      r.detail(recorder_->status_detail());
    } catch (...) {
    }
  }

  double default_rate_hz() const override { return 200.0; }

 private:
  static std::map<std::string, dds::QosProfile, std::less<>> overrides_of(runtime::ComponentContext& ctx) {
    // The context only answers per topic; ask it for every registry topic.
    std::map<std::string, dds::QosProfile, std::less<>> m;
    for (const auto& info : dds::all_topics()) {
      if (info.is_template()) continue;
      const auto q = ctx.qos_for(info.pattern);
      if (q.profile) m[std::string(info.pattern)] = *q.profile;
    }
    return m;
  }

  runtime::ComponentContext* ctx_ = nullptr;
  std::unique_ptr<Recorder> recorder_;
  bool live_ = false;
  int64_t next_live_ns_ = 0;
};

}  // namespace

void register_components(runtime::ComponentRegistry& r) {
  r.add({"logger", "records the deployment's topics to MCAP (episodes, health, loss counts)",
         [] { return std::make_unique<LoggerNode>(); }});
}

}  // namespace sa::logger
