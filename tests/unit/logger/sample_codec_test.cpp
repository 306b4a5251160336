// Cyclone's own deserializer through the codec: what dds_write serialized comes back as
// the same struct; damaged bytes are refused.
#include "sa/logger/sample_codec.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <random>
#include <vector>

#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::logger {
namespace {

template <class T>
std::vector<std::vector<std::byte>> serialize_via_dds(dds::Participant& p, const dds::Topic<T>& topic,
                                                      const std::vector<T>& samples) {
  dds::QosOptions qo;
  qo.profile = dds::QosProfile::record;
  dds::Writer<T> w(p, topic, qo);
  dds::Reader<T> r(p, topic, qo);
  for (const auto& s : samples) EXPECT_TRUE(w.write(s));
  std::vector<std::vector<std::byte>> out;
  for (;;) {
    ddsi_serdata* sd[16];
    dds_sample_info_t si[16];
    const int n = dds_takecdr(r.handle(), sd, 16, si, DDS_ANY_STATE);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      std::vector<std::byte> b(ddsi_serdata_size(sd[i]));
      ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
      ddsi_serdata_unref(sd[i]);
      out.push_back(std::move(b));
    }
  }
  return out;
}

class Codec : public testing::Test {
 protected:
  Codec() {
    dds::DomainConfig dc;
    dc.domain_id = 150 + static_cast<uint32_t>(getpid() % 50);
    dc.isolated = true;
    p_ = std::make_unique<dds::Participant>(dc);
  }
  std::unique_ptr<dds::Participant> p_;
  SampleCodec codec_;
};

TEST_F(Codec, PlainTypeRoundTrip) {
  std::vector<sa_msg_JointState> in(5);
  for (int k = 0; k < 5; ++k) {
    in[k] = {};
    copy_string(in[k].header.source, "leader_control");
    in[k].header.seq = 10 + k;
    in[k].header.stamp_ns = -7 + k;
    for (int j = 0; j < 7; ++j) {
      in[k].q[j] = 0.1 * j + k;
      in[k].dq[j] = -0.5 * j;
      in[k].tau_ext[j] = 1e-9 * j;
      in[k].tdpa_E_in[j] = 1e300;
    }
  }
  const auto bytes = serialize_via_dds(*p_, dds::topics::leader_joint_state(), in);
  ASSERT_EQ(bytes.size(), in.size());
  for (size_t k = 0; k < in.size(); ++k) {
    sa_msg_JointState out{};
    ASSERT_TRUE(codec_.decode(&sa_msg_JointState_desc, bytes[k], &out));
    EXPECT_EQ(std::memcmp(&out, &in[k], sizeof out), 0) << k;
  }
}

TEST_F(Codec, TypeWithSequencesAndStrings) {
  std::vector<uint8_t> pixels(5000);
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<uint8_t>(i * 7);
  foxglove_CompressedImage img{};
  img.timestamp.sec = 12;
  img.timestamp.nsec = 34;
  img.frame_id = const_cast<char*>("left");
  img.format = const_cast<char*>("jpeg");
  img.data._buffer = pixels.data();
  img.data._length = static_cast<uint32_t>(pixels.size());
  img.data._maximum = img.data._length;
  const auto bytes = serialize_via_dds(*p_, dds::topics::camera_image("left"), std::vector{img});
  ASSERT_EQ(bytes.size(), 1u);
  foxglove_CompressedImage out{};
  ASSERT_TRUE(codec_.decode(&foxglove_CompressedImage_desc, bytes[0], &out));
  EXPECT_EQ(out.timestamp.sec, 12u);
  EXPECT_EQ(out.timestamp.nsec, 34u);
  EXPECT_STREQ(out.frame_id, "left");
  EXPECT_STREQ(out.format, "jpeg");
  ASSERT_EQ(out.data._length, pixels.size());
  EXPECT_EQ(std::memcmp(out.data._buffer, pixels.data(), pixels.size()), 0);
  dds_sample_free(&out, &foxglove_CompressedImage_desc, DDS_FREE_CONTENTS);
}

TEST_F(Codec, RefusesDamagedBytes) {
  sa_msg_Event e{};
  copy_string(e.kind, "trial_start");
  copy_string(e.detail, "task=C");
  const auto all = serialize_via_dds(*p_, dds::topics::event(), std::vector{e});
  ASSERT_EQ(all.size(), 1u);
  const std::vector<std::byte>& bytes = all[0];
  sa_msg_Event out{};
  ASSERT_TRUE(codec_.decode(&sa_msg_Event_desc, bytes, &out));
  EXPECT_STREQ(out.kind, "trial_start");
  // Truncations of the string part, and a string length beyond its bound.
  int refused = 0;
  for (size_t n = 4; n < bytes.size() - 8; ++n) {
    std::vector<std::byte> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    sa_msg_Event o{};
    refused += codec_.decode(&sa_msg_Event_desc, cut, &o) ? 0 : 1;
  }
  EXPECT_EQ(refused, static_cast<int>(bytes.size() - 12)) << "every truncation must be refused";
  auto huge = bytes;
  const uint8_t len[4] = {0xa0, 0x86, 0x01, 0x00};  // 100000, little-endian: Header.source length
  for (int i = 0; i < 4; ++i) huge[4 + i] = std::byte{len[i]};
  sa_msg_Event o{};
  EXPECT_FALSE(codec_.decode(&sa_msg_Event_desc, huge, &o));
  std::mt19937 rng(1);
  for (int i = 0; i < 300; ++i) {
    std::vector<std::byte> junk(4 + rng() % 400);
    for (auto& b : junk) b = std::byte(rng());
    junk[0] = std::byte{0};
    junk[1] = std::byte{1};
    sa_msg_ComponentStatus s{};
    if (codec_.decode(&sa_msg_ComponentStatus_desc, junk, &s)) {
      dds_sample_free(&s, &sa_msg_ComponentStatus_desc, DDS_FREE_CONTENTS);
    }
  }
}

}  // namespace
}  // namespace sa::logger
