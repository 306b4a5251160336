// Round trip: a known stream recorded by the logger component in a lockstep deployment and
// read back with the project's MCAP reader is byte-identical, sample by sample, to what an
// independent dds_takecdr reader on the same topics received; counts are equal; nothing lost.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "logger_test_util.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/logger/recording_info.hpp"

namespace sa::logger_test {
namespace {

struct Capture {
  std::string topic;
  dds::Entity reader;
  std::vector<std::vector<std::byte>> samples;
  void take() {
    for (;;) {
      ddsi_serdata* sd[64];
      dds_sample_info_t si[64];
      const int n = dds_takecdr(reader.get(), sd, 64, si, DDS_ANY_STATE);
      if (n <= 0) return;
      for (int i = 0; i < n; ++i) {
        if (si[i].valid_data) {
          std::vector<std::byte> b(ddsi_serdata_size(sd[i]));
          ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
          samples.push_back(std::move(b));
        }
        ddsi_serdata_unref(sd[i]);
      }
      if (n < 64) return;
    }
  }
};

std::string deployment(const fs::path& out, const std::string& logger_params, const std::string& logger_rate) {
  return "name: logger_roundtrip\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
         "\nprocesses:\n  - name: all\n    components:\n"
         "      - type: logger_test_source\n        rate_hz: 1000\n"
         "        params: {cameras: [left], image_bytes: 4000, camera_fps: 30,\n"
         "                 events: [{t: 0.5, kind: phase, detail: \"from=free to=rim\"}]}\n"
         "      - type: logger\n        rate_hz: " + logger_rate + "\n        params: {out: \"" + out.string() + "\"" +
         logger_params + "}\n";
}

void round_trip(const std::string& compression, const std::string& rate) {
  SCOPED_TRACE(compression + " at " + rate + " Hz");
  register_all();
  const uint64_t period_ns = static_cast<uint64_t>(1e9 / std::stod(rate));
  const fs::path dir = test::temp_dir("logger-rt");
  const fs::path file = dir / "rt.mcap";
  auto spec = runtime::parse_deployment(deployment(file, ", compression: " + compression, rate), "rt.yaml");
  runtime::HostOptions ho;
  ho.install_signal_handlers = false;
  runtime::ProcessHost host(spec, "", ho);
  host.configure();
  // The independent capture: one reader per topic the source writes, keeping everything.
  std::vector<Capture> caps;
  for (const auto& name : {dds::topics::follower_joint_state().name, dds::topics::follower_ee_pose().name,
                           dds::topics::follower_ee_wrench().name, dds::topics::leader_joint_state().name,
                           dds::topics::autonomy_level().name, dds::topics::skill_wrench().name,
                           dds::topics::contact_state().name, dds::topics::camera_image("left").name,
                           dds::topics::camera_frame_info("left").name, dds::topics::event().name}) {
    const dds::TopicInfo* info = dds::find_topic(name);
    ASSERT_NE(info, nullptr);
    auto qos = dds::make_qos(info->qos, {});
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_deadline(qos.get(), DDS_INFINITY);
    if (info->qos == dds::QosProfile::event) dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
    const dds_entity_t r = dds_create_reader(host.participant().handle(), host.participant().topic(*info, name),
                                             qos.get(), nullptr);
    ASSERT_GT(r, 0);
    caps.push_back({name, dds::Entity(r), {}});
  }
  for (int chunk = 0; chunk < 15; ++chunk) {
    host.run_ticks(100);
    for (auto& c : caps) c.take();
  }
  host.deactivate_all();
  for (auto& c : caps) c.take();

  const auto rec = read_topics(file);
  for (const auto& c : caps) {
    SCOPED_TRACE(c.topic);
    ASSERT_TRUE(rec.count(c.topic)) << "topic missing from the recording";
    const auto& got = rec.at(c.topic);
    ASSERT_EQ(got.size(), c.samples.size()) << "count";
    EXPECT_GT(got.size(), 0u);
    for (size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].data, c.samples[i]) << "sample " << i << " differs";
      // Lockstep: log time = the logger's tick, publish time = the sample's own stamp.
      ASSERT_LE(got[i].publish_time, got[i].log_time);
      ASSERT_LT(got[i].log_time, got[i].publish_time + period_ns);
    }
  }
  EXPECT_EQ(rec.at("sa/follower/joint_state").size(), 1500u);
  EXPECT_EQ(rec.at("sa/camera/left/image").size(), 45u);  // 30 fps for 1.5 s

  mcap::Reader r(file);
  ASSERT_TRUE(r.has_summary()) << r.summary_problem();
  const auto v = r.verify();
  EXPECT_TRUE(v.ok()) << v.to_string();
  for (const auto& ci : r.chunk_indexes()) EXPECT_EQ(ci.compression, compression == "none" ? "" : compression);
  for (const auto& [id, ch] : r.channels()) {
    const dds::TopicInfo* info = dds::find_topic(ch.topic);
    ASSERT_NE(info, nullptr) << ch.topic;
    EXPECT_EQ(ch.message_encoding, "cdr");
    EXPECT_EQ(r.schemas().at(ch.schema_id).name, info->type_name) << ch.topic;
    EXPECT_EQ(r.schemas().at(ch.schema_id).encoding, "omgidl");
    EXPECT_EQ(ch.metadata.at("type"), info->type_name);
    EXPECT_EQ(ch.metadata.at("qos"), dds::to_string(info->qos));
  }
  const auto s = logger::summarize_recording(file);
  ASSERT_TRUE(s.recording);
  EXPECT_EQ(s.recording->at("lost"), "0");
  EXPECT_EQ(s.recording->at("dropped"), "0");
  EXPECT_EQ(s.recording->at("received"), s.recording->at("written"));
  EXPECT_EQ(s.recording->at("clock"), "simulated");
  fs::remove_all(dir);
}

TEST(LoggerRoundTrip, ByteIdenticalZstdAtTheDefaultRate) { round_trip("zstd", "200"); }
TEST(LoggerRoundTrip, ByteIdenticalLz4At1kHz) { round_trip("lz4", "1000"); }
TEST(LoggerRoundTrip, ByteIdenticalUncompressed) { round_trip("none", "50"); }

TEST(LoggerTopics, GlobsSelectAndExclude) {
  const fs::path dir = test::temp_dir("logger-sel");
  const fs::path file = dir / "sel.mcap";
  run_lockstep(deployment(file, ", topics: [\"sa/follower/*\", \"sa/camera/**\"], exclude: [sa/follower/ee_pose, "
                                "\"sa/camera/*/image\"]",
                          "200"),
               300);
  const auto rec = read_topics(file);
  std::set<std::string> topics;
  for (const auto& [t, m] : rec) topics.insert(t);
  EXPECT_EQ(topics, (std::set<std::string>{"sa/follower/joint_state", "sa/follower/ee_wrench",
                                           "sa/camera/left/frame_info"}));
  fs::remove_all(dir);
}

TEST(LoggerTopics, UnknownTopicNameIsAConfigErrorWithSuggestions) {
  const fs::path dir = test::temp_dir("logger-bad");
  try {
    run_lockstep(deployment(dir / "x.mcap", ", topics: [sa/folower/joint_state]", "200"), 1);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sa/folower/joint_state"), std::string::npos) << what;
    EXPECT_NE(what.find("sa/follower/joint_state"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "x.mcap"));
  fs::remove_all(dir);
}

TEST(LoggerTopics, EmptyOutputLeavesTheLoggerIdle) {
  const fs::path dir = test::temp_dir("logger-idle");
  EXPECT_EQ(run_lockstep("name: idle\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                             "\nprocesses:\n  - name: all\n    components:\n      - type: logger_test_source\n"
                             "      - type: logger\n        params: {out: \"\"}\n",
                         200),
            200u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sa::logger_test
