// sa::cdr decodes what Cyclone itself serialises: project samples are written through the
// generated C types, taken back as CDR (dds_takecdr + ddsi_serdata_to_ser) and decoded with
// the embedded IDL; every field is compared with what was written. Both XCDR1 (the default
// for @final types) and XCDR2 (writer data representation set to XCDR2).
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "sa/cdr/cdr.hpp"
#include "sa/dds/endpoint.hpp"
#include "sa/idl/idl_text.hpp"
#include "sa/test/support.hpp"

namespace {

namespace topics = sa::dds::topics;
using sa::cdr::Value;

class CycloneCdr : public ::testing::TestWithParam<dds_data_representation_id_t> {
 protected:
  static void SetUpTestSuite() {
    schema_ = new sa::cdr::Schema(sa::idl::idl_text(), "idl/sa_msgs.idl");
    sa::dds::DomainConfig c;
    c.domain_id = sa::test::unique_domain();
    c.isolated = true;
    participant_ = new sa::dds::Participant(c);
  }
  static void TearDownTestSuite() {
    delete participant_;
    delete schema_;
  }

  // Writes `sample` on `topic` with the representation under test and returns the bytes a
  // reader takes.
  template <class T>
  std::vector<std::byte> roundtrip(const sa::dds::Topic<T>& topic, const T& sample) {
    const dds_entity_t t = participant_->topic(*topic.info, topic.name);
    sa::dds::QosPtr q = sa::dds::make_qos(sa::dds::QosProfile::record);
    const dds_data_representation_id_t both[] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q.get(), 2, both);
    sa::dds::Entity reader(dds_create_reader(participant_->handle(), t, q.get(), nullptr));
    EXPECT_GT(reader.get(), 0);
    const dds_data_representation_id_t rep = GetParam();
    dds_qset_data_representation(q.get(), 1, &rep);
    sa::dds::Entity writer(dds_create_writer(participant_->handle(), t, q.get(), nullptr));
    EXPECT_GT(writer.get(), 0);
    EXPECT_EQ(dds_write(writer.get(), &sample), DDS_RETCODE_OK);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t si;
    std::vector<std::byte> bytes;
    // Local delivery is synchronous with a reliable reader; poll briefly anyway.
    sa::test::wait_for([&] { return dds_takecdr(reader.get(), &sd, 1, &si, DDS_ANY_STATE) == 1; }, 2.0);
    if (sd == nullptr) {
      ADD_FAILURE() << "no sample on " << topic.name;
      return bytes;
    }
    bytes.resize(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(sd);
    // The encapsulation Cyclone chose: 00 01 (XCDR1 LE) or 00 07 (XCDR2 LE) for @final types.
    EXPECT_EQ(std::to_integer<int>(bytes.at(1)), rep == DDS_DATA_REPRESENTATION_XCDR1 ? 0x01 : 0x07);
    return bytes;
  }

  Value decode(const char* type, const std::vector<std::byte>& bytes) {
    return sa::cdr::decode(schema_->get(type), bytes);
  }

  static void expect_header(const Value& v, const sa_msg_SampleHeader& h) {
    const Value& hv = *v.member("header");
    EXPECT_EQ(hv.member("source")->as_string(), h.source);
    EXPECT_EQ(hv.member("seq")->as_uint(), h.seq);
    EXPECT_EQ(hv.member("stamp_ns")->as_int(), h.stamp_ns);
  }

  template <size_t N>
  static void expect_array(const Value* v, const double (&a)[N], const char* what) {
    ASSERT_NE(v, nullptr) << what;
    ASSERT_EQ(v->size(), N) << what;
    for (size_t i = 0; i < N; ++i) EXPECT_EQ((*v)[i].as_double(), a[i]) << what << "[" << i << "]";
  }

  static sa_msg_SampleHeader header(const char* source, uint64_t seq, int64_t stamp) {
    sa_msg_SampleHeader h{};
    std::strncpy(h.source, source, sizeof(h.source) - 1);
    h.seq = seq;
    h.stamp_ns = stamp;
    return h;
  }

  static sa::cdr::Schema* schema_;
  static sa::dds::Participant* participant_;
};

sa::cdr::Schema* CycloneCdr::schema_ = nullptr;
sa::dds::Participant* CycloneCdr::participant_ = nullptr;

TEST_P(CycloneCdr, Wrench) {
  sa_msg_Wrench w{};
  w.header = header("follower_control", 77, -123456789012345LL);
  const double f[3] = {1.25, -2.5, 1e-300}, t[3] = {std::numeric_limits<double>::max(), -0.0, 3.0};
  std::memcpy(w.force, f, sizeof f);
  std::memcpy(w.torque, t, sizeof t);
  const Value v = decode("sa::msg::Wrench", roundtrip(topics::follower_ee_wrench(), w));
  expect_header(v, w.header);
  expect_array(v.member("force"), w.force, "force");
  expect_array(v.member("torque"), w.torque, "torque");
}

TEST_P(CycloneCdr, JointStateAndPassivityState) {
  sa_msg_JointState j{};
  j.header = header("leader_control", 1, 1700000000123456789LL);
  for (int i = 0; i < 7; ++i) {
    j.q[i] = 0.1 * i - 0.35;
    j.dq[i] = -1.0 / (i + 1);
    j.tau_ext[i] = 1e3 * i;
    j.tdpa_E_in[i] = std::ldexp(1.0, -i * 10);
  }
  const Value v = decode("sa::msg::JointState", roundtrip(topics::leader_joint_state(), j));
  expect_header(v, j.header);
  expect_array(v.member("q"), j.q, "q");
  expect_array(v.member("dq"), j.dq, "dq");
  expect_array(v.member("tau_ext"), j.tau_ext, "tau_ext");
  expect_array(v.member("tdpa_E_in"), j.tdpa_E_in, "tdpa_E_in");

  sa_msg_PassivityState p{};
  p.header = header("tdpa", 9, 5);
  for (int i = 0; i < 7; ++i) {
    p.energy[i] = -0.5 * i;
    p.alpha[i] = 2.0 * i;
    p.dissipated[i] = 0.125 * i;
  }
  p.enabled = true;
  const Value pv = decode("sa::msg::PassivityState", roundtrip(topics::leader_tdpa(), p));
  expect_header(pv, p.header);
  expect_array(pv.member("energy"), p.energy, "energy");
  expect_array(pv.member("alpha"), p.alpha, "alpha");
  expect_array(pv.member("dissipated"), p.dissipated, "dissipated");
  EXPECT_TRUE(pv.member("enabled")->as_bool());
}

TEST_P(CycloneCdr, ComponentStatusWithSequencesStringsAndEnum) {
  sa_msg_ComponentStatus s{};
  s.header = header("follower_sim", 3, 42);
  std::strcpy(s.component, "follower_sim");
  std::strcpy(s.type, "follower_sim");
  std::strcpy(s.process, "follower");
  std::strcpy(s.host, "host-with-a-rather-long-name.example.org");
  s.pid = -17;
  s.state = sa_msg_STATE_ERROR;
  s.rate_configured_hz = 1000;
  s.rate_measured_hz = 999.5;
  s.jitter_p50_us = 12.5;
  s.jitter_p99_us = 80.25;
  s.step_time_p99_us = 33;
  s.ticks = 1ULL << 40;
  s.overruns = 2;
  s.deadline_misses = 5;
  sa_msg_Counter counters[3] = {};
  for (int i = 0; i < 3; ++i) {
    std::snprintf(counters[i].name, sizeof(counters[i].name), "counter_%d", i);
    counters[i].value = -1000 * i;
  }
  s.counters = {3, 3, counters, false};
  char writes[2][64] = {"sa/follower/robot_state", "sa/sim/ground_truth"};
  s.writes = {2, 2, writes, false};
  s.reads = {0, 0, nullptr, false};
  std::strcpy(s.detail, "running");
  const Value v = decode("sa::msg::ComponentStatus", roundtrip(topics::status(), s));
  expect_header(v, s.header);
  EXPECT_EQ(v.member("component")->as_string(), s.component);
  EXPECT_EQ(v.member("type")->as_string(), s.type);
  EXPECT_EQ(v.member("process")->as_string(), s.process);
  EXPECT_EQ(v.member("host")->as_string(), s.host);
  EXPECT_EQ(v.member("pid")->as_int(), s.pid);
  EXPECT_EQ(v.member("state")->as_int(), sa_msg_STATE_ERROR);
  EXPECT_EQ(v.member("state")->type->enumerator_name(v.member("state")->as_int()), "STATE_ERROR");
  EXPECT_EQ(v.member("rate_configured_hz")->as_double(), s.rate_configured_hz);
  EXPECT_EQ(v.member("rate_measured_hz")->as_double(), s.rate_measured_hz);
  EXPECT_EQ(v.member("jitter_p50_us")->as_double(), s.jitter_p50_us);
  EXPECT_EQ(v.member("jitter_p99_us")->as_double(), s.jitter_p99_us);
  EXPECT_EQ(v.member("step_time_p99_us")->as_double(), s.step_time_p99_us);
  EXPECT_EQ(v.member("ticks")->as_uint(), s.ticks);
  EXPECT_EQ(v.member("overruns")->as_uint(), s.overruns);
  EXPECT_EQ(v.member("deadline_misses")->as_uint(), s.deadline_misses);
  const Value& c = *v.member("counters");
  ASSERT_EQ(c.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c[i].member("name")->as_string(), counters[i].name);
    EXPECT_EQ(c[i].member("value")->as_int(), counters[i].value);
  }
  ASSERT_EQ(v.member("writes")->size(), 2u);
  EXPECT_EQ((*v.member("writes"))[0].as_string(), writes[0]);
  EXPECT_EQ((*v.member("writes"))[1].as_string(), writes[1]);
  EXPECT_EQ(v.member("reads")->size(), 0u);
  EXPECT_EQ(v.member("detail")->as_string(), s.detail);
}

TEST_P(CycloneCdr, SkillStatusSequenceOfStructsAndOfStrings) {
  sa_msg_SkillStatus s{};
  s.header = header("skill_library", 8, 9);
  std::strcpy(s.skill, "wiggle");
  std::strcpy(s.version, "1.2.3");
  s.params_hash = 0xcbf29ce484222325ULL;
  sa_msg_Parameter params[2] = {};
  std::strcpy(params[0].key, "amplitude_rx");
  params[0].value = 1.5;
  std::strcpy(params[1].key, "frequency_ry");
  params[1].value = -2.75;
  s.params = {2, 2, params, false};
  char available[3][32] = {"wiggle", "spiral", "push"};
  s.available = {3, 3, available, false};
  const Value v = decode("sa::msg::SkillStatus", roundtrip(topics::skill_status(), s));
  expect_header(v, s.header);
  EXPECT_EQ(v.member("skill")->as_string(), "wiggle");
  EXPECT_EQ(v.member("version")->as_string(), "1.2.3");
  EXPECT_EQ(v.member("params_hash")->as_uint(), s.params_hash);
  ASSERT_EQ(v.member("params")->size(), 2u);
  EXPECT_EQ((*v.member("params"))[1].member("key")->as_string(), "frequency_ry");
  EXPECT_EQ((*v.member("params"))[1].member("value")->as_double(), -2.75);
  ASSERT_EQ(v.member("available")->size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ((*v.member("available"))[i].as_string(), available[i]);
}

TEST_P(CycloneCdr, TaskDescriptionAndContactStateEnums) {
  sa_msg_TaskDescription t{};
  t.header = header("follower_sim", 1, 2);
  std::strcpy(t.name, "E");
  t.shape = sa_msg_SHAPE_HEXAGON;
  t.peg_size[0] = 0.011;
  t.peg_length = 0.05;
  t.clearance = 1e-4;
  t.hole_depth = 0.03;
  t.success_depth = 0.025;
  const double pos[3] = {0.4, -0.1, 0.2}, quat[4] = {0, 0, 0.38268343236508978, 0.92387953251128674};
  std::memcpy(t.hole_position, pos, sizeof pos);
  std::memcpy(t.hole_quaternion, quat, sizeof quat);
  t.friction = 0.3;
  const Value v = decode("sa::msg::TaskDescription", roundtrip(topics::task(), t));
  expect_header(v, t.header);
  EXPECT_EQ(v.member("name")->as_string(), "E");
  EXPECT_EQ(v.member("shape")->as_int(), sa_msg_SHAPE_HEXAGON);
  expect_array(v.member("peg_size"), t.peg_size, "peg_size");
  EXPECT_EQ(v.member("peg_length")->as_double(), t.peg_length);
  EXPECT_EQ(v.member("clearance")->as_double(), t.clearance);
  EXPECT_EQ(v.member("hole_depth")->as_double(), t.hole_depth);
  EXPECT_EQ(v.member("success_depth")->as_double(), t.success_depth);
  expect_array(v.member("hole_position"), t.hole_position, "hole_position");
  expect_array(v.member("hole_quaternion"), t.hole_quaternion, "hole_quaternion");
  EXPECT_EQ(v.member("friction")->as_double(), t.friction);

  sa_msg_ContactState c{};
  c.header = header("state_understanding", 4, 5);
  c.phase = sa_msg_PHASE_JAMMED;
  c.lateral_force = 3.5;
  c.axial_force = -12.0;
  c.depth = 0.0123;
  c.lateral_offset = 1e-5;
  c.near_hole = true;
  c.first_contact = false;
  const Value cv = decode("sa::msg::ContactState", roundtrip(topics::contact_state(), c));
  expect_header(cv, c.header);
  EXPECT_EQ(cv.member("phase")->as_int(), sa_msg_PHASE_JAMMED);
  EXPECT_EQ(cv.member("lateral_force")->as_double(), 3.5);
  EXPECT_EQ(cv.member("axial_force")->as_double(), -12.0);
  EXPECT_EQ(cv.member("depth")->as_double(), 0.0123);
  EXPECT_EQ(cv.member("lateral_offset")->as_double(), 1e-5);
  EXPECT_TRUE(cv.member("near_hole")->as_bool());
  EXPECT_FALSE(cv.member("first_contact")->as_bool());
}

TEST_P(CycloneCdr, CompressedImageOctetsAndUnboundedStrings) {
  std::vector<uint8_t> data(1001);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 7 + 3);
  char frame[] = "left";
  char format[] = "jpeg";
  foxglove_CompressedImage img{};
  img.timestamp.sec = 1700000000u;
  img.timestamp.nsec = 999999999u;
  img.frame_id = frame;
  img.data = {static_cast<uint32_t>(data.size()), static_cast<uint32_t>(data.size()), data.data(), false};
  img.format = format;
  const Value v = decode("foxglove::CompressedImage", roundtrip(topics::camera_image("left"), img));
  EXPECT_EQ(v.member("timestamp")->member("sec")->as_uint(), img.timestamp.sec);
  EXPECT_EQ(v.member("timestamp")->member("nsec")->as_uint(), img.timestamp.nsec);
  EXPECT_EQ(v.member("frame_id")->as_string(), "left");
  EXPECT_EQ(v.member("format")->as_string(), "jpeg");
  const Value& d = *v.member("data");
  ASSERT_EQ(d.size(), data.size());
  for (size_t i = 0; i < data.size(); ++i) ASSERT_EQ(d[i].as_uint(), data[i]) << i;
}

TEST_P(CycloneCdr, EventWithLongBoundedString) {
  sa_msg_Event e{};
  e.header = header("trial", 12, 13);
  std::strcpy(e.kind, "trial_end");
  std::string detail;
  for (int i = 0; i < 50; ++i) detail += "k" + std::to_string(i) + "=v ";
  std::strncpy(e.detail, detail.c_str(), sizeof(e.detail) - 1);
  e.value = 0.5;
  const Value v = decode("sa::msg::Event", roundtrip(topics::event(), e));
  expect_header(v, e.header);
  EXPECT_EQ(v.member("kind")->as_string(), "trial_end");
  EXPECT_EQ(v.member("detail")->as_string(), e.detail);
  EXPECT_EQ(v.member("value")->as_double(), 0.5);
}

TEST_P(CycloneCdr, DecodedSampleFormatsLikeTheWrittenValues) {
  // End to end through the formatter: the JSON selection of a Wrench shows the written numbers.
  sa_msg_Wrench w{};
  w.header = header("fmt", 5, 6);
  w.force[0] = 0.125;
  w.force[1] = -4;
  w.force[2] = 1e6;
  const auto bytes = roundtrip(topics::skill_wrench(), w);
  sa::cdr::SampleFormatter f(schema_->get("sa::msg::Wrench"), sa::cdr::Format::json, {"header.seq", "force"});
  EXPECT_EQ(f.format(sa::cdr::decode(schema_->get("sa::msg::Wrench"), bytes)),
            "{\"header.seq\":5,\"force\":[0.125,-4,1e+06]}\n");
}

INSTANTIATE_TEST_SUITE_P(Representations, CycloneCdr,
                         ::testing::Values(DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2),
                         [](const ::testing::TestParamInfo<dds_data_representation_id_t>& p) {
                           return std::string(p.param == DDS_DATA_REPRESENTATION_XCDR1 ? "xcdr1" : "xcdr2");
                         });

}  // namespace
