// Load: the full trial graph (deployment/sim_trial.yaml, lockstep) for 60 s of simulated time,
// every 1 kHz control topic, plus a synthetic 2 x 30 fps stream of 640x480-JPEG-sized images,
// recorded with one interactive episode over almost all of it. Zero lost samples, checked
// independently of the logger's own counters: every writer's sequence numbers in the file
// are exactly 1..N (decoded with Cyclone's deserializer), and every image has its frame info.
#include <chrono>
#include <cstdio>

#include "logger_test_util.hpp"
#include "sa/common/paths.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/logger/sample_codec.hpp"

namespace sa::logger_test {
namespace {

TEST(LoggerLoad, SixtySecondsOfTrialPlusTwoCamerasWithoutLoss) {
  register_all();
  const fs::path dir = test::temp_dir("logger-load");
  const fs::path file = dir / "load.mcap";
  auto spec = runtime::load_deployment(project_path("deployment/sim_trial.yaml"),
                                       {{"executor", "lockstep"}, {"time_limit_s", "120"}});
  spec.domain = test::unique_domain();
  // The trial monitor would end the run at the insertion; keep the graph running 60 s.
  std::erase_if(spec.processes, [](const runtime::ProcessSpec& p) { return p.name == "trial_monitor"; });
  runtime::ProcessSpec extra;
  extra.name = "logger_load";
  runtime::ComponentSpec cams;
  cams.name = "cameras";
  cams.type = "logger_test_source";
  cams.rate_hz = 1000;
  cams.params = YAML::Load(
      "{topics: [], cameras: [left, right], image_bytes: 50000, camera_fps: 30,"
      " commands: [{t: 1.0, args: \"start operator=load\"}, {t: 59.0, args: \"stop outcome=done\"}]}");
  runtime::ComponentSpec logger;
  logger.name = "logger";
  logger.type = "logger";
  logger.params = YAML::Load("{out: \"" + file.string() + "\", compression: zstd}");
  extra.components = {cams, logger};
  spec.processes.push_back(extra);

  const auto t0 = std::chrono::steady_clock::now();
  {
    runtime::HostOptions ho;
    ho.install_signal_handlers = false;
    runtime::ProcessHost host(spec, "", ho);
    host.configure();
    EXPECT_EQ(host.run_ticks(60'000), 60'000u);
    host.deactivate_all();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto s = logger::summarize_recording(file);
  ASSERT_TRUE(s.has_summary);
  ASSERT_TRUE(s.recording);
  EXPECT_EQ(s.recording->at("lost"), "0");
  EXPECT_EQ(s.recording->at("dropped"), "0");
  EXPECT_EQ(s.recording->at("received"), s.recording->at("written"));
  ASSERT_EQ(s.episodes.size(), 1u);
  EXPECT_EQ(s.episodes[0].health, "ok") << "the load itself must not make the episode bad";

  // Independent count: decode every header with Cyclone and demand 1..N per writer.
  logger::SampleCodec codec;
  mcap::Reader r(file);
  std::map<std::pair<std::string, std::string>, std::vector<uint64_t>> seqs;
  std::map<std::string, std::vector<int64_t>> image_stamps, info_stamps;
  uint64_t control_topics = 0, control_samples = 0, bytes = 0;
  std::set<std::string> control;
  std::vector<std::byte> buf;
  r.read_messages({}, [&](const mcap::MessageView& m) {
    bytes += m.data.size();
    const dds::TopicInfo* info = dds::find_topic(m.channel->topic);
    EXPECT_NE(info, nullptr) << m.channel->topic;
    if (info == nullptr) return true;
    if (info->id == "camera_image") {
      foxglove_CompressedImage img{};
      EXPECT_TRUE(codec.decode(info->descriptor, m.data, &img));
      image_stamps[m.channel->topic].push_back(static_cast<int64_t>(img.timestamp.sec) * 1'000'000'000 +
                                               img.timestamp.nsec);
      dds_sample_free(&img, info->descriptor, DDS_FREE_CONTENTS);
      return true;
    }
    buf.assign(info->descriptor->m_size + 64, std::byte{0});
    EXPECT_TRUE(codec.decode(info->descriptor, m.data, buf.data())) << m.channel->topic;
    // Every project type starts with sa_msg_SampleHeader.
    const auto* h = reinterpret_cast<const sa_msg_SampleHeader*>(buf.data());
    seqs[{m.channel->topic, h->source}].push_back(h->seq);
    if (info->id == "camera_frame_info") info_stamps[m.channel->topic].push_back(h->stamp_ns);
    if (info->qos == dds::QosProfile::control) {
      control.insert(m.channel->topic);
      ++control_samples;
    }
    dds_sample_free(buf.data(), info->descriptor, DDS_FREE_CONTENTS);
    return true;
  });
  control_topics = control.size();
  for (const auto& [key, v] : seqs) {
    SCOPED_TRACE(key.first + " from " + key.second);
    ASSERT_FALSE(v.empty());
    EXPECT_EQ(v.front(), 1u) << "the logger subscribed before the first sample";
    for (size_t i = 1; i < v.size(); ++i) ASSERT_EQ(v[i], v[i - 1] + 1) << "gap after " << v[i - 1];
  }
  EXPECT_GE(control_topics, 12u) << "the trial graph's 1 kHz topics";
  EXPECT_GE(control_samples, control_topics * 59'000) << "at 1 kHz for 60 s";
  for (const char* cam : {"left", "right"}) {
    const auto& img = image_stamps["sa/camera/" + std::string(cam) + "/image"];
    const auto& inf = info_stamps["sa/camera/" + std::string(cam) + "/frame_info"];
    EXPECT_EQ(img.size(), 1800u) << cam;  // 30 fps x 60 s
    EXPECT_EQ(img, inf) << "every image has its frame info, same stamps";
  }
  std::printf("[ load ] %llu control samples on %llu topics + %zu images, %.1f MB payload, %.1f MB file, "
              "episode commit copy %s s, %.1f s wall\n",
              static_cast<unsigned long long>(control_samples), static_cast<unsigned long long>(control_topics),
              image_stamps["sa/camera/left/image"].size() * 2, static_cast<double>(bytes) / 1e6,
              static_cast<double>(s.file_size) / 1e6, "(see logger log)", wall);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sa::logger_test
