// The header parser against hand-built CDR (the OMG rules, written out here) and against
// what Cyclone itself serializes.
#include "sa/logger/cdr_header.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "sa/dds/endpoint.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::logger {
namespace {

// XCDR1/XCDR2 encoding of Header{source, seq, stamp} followed by `tail` filler bytes.
std::vector<std::byte> header_cdr(uint8_t encap, const std::string& source, uint64_t seq, int64_t stamp,
                                  size_t max_align, bool big_endian) {
  std::vector<std::byte> b = {std::byte{0}, std::byte{encap}, std::byte{0}, std::byte{0}};
  size_t base = 4;
  if (encap == 0x08 || encap == 0x09) {
    for (int i = 0; i < 4; ++i) b.push_back(std::byte{0x55});  // DHEADER
  }
  auto put = [&](const void* p, size_t n) {
    const size_t a = n < max_align ? n : max_align;
    while ((b.size() - base) % a != 0) b.push_back(std::byte{0});
    unsigned char tmp[8];
    std::memcpy(tmp, p, n);
    if (big_endian) std::reverse(tmp, tmp + n);
    for (size_t i = 0; i < n; ++i) b.push_back(std::byte{tmp[i]});
  };
  const uint32_t len = static_cast<uint32_t>(source.size() + 1);
  put(&len, 4);
  for (char c : source) b.push_back(std::byte(c));
  b.push_back(std::byte{0});
  put(&seq, 8);
  put(&stamp, 8);
  for (int i = 0; i < 16; ++i) b.push_back(std::byte{0x77});
  return b;
}

TEST(CdrHeader, ParsesEveryEncapsulation) {
  struct Case {
    uint8_t encap;
    size_t align;
    bool be;
  };
  for (const Case c : {Case{0x01, 8, false}, Case{0x00, 8, true}, Case{0x07, 4, false}, Case{0x06, 4, true},
                       Case{0x09, 4, false}, Case{0x08, 4, true}}) {
    SCOPED_TRACE(static_cast<int>(c.encap));
    // Source lengths 1..31 move the 64-bit fields through every alignment case.
    for (size_t n = 0; n <= 31; n += 1) {
      const std::string src(n, 'a' + static_cast<char>(n % 26));
      const auto b = header_cdr(c.encap, src, 0x0102030405060708ull + n, -1234567890123ll - static_cast<int64_t>(n),
                                c.align, c.be);
      SampleHeader h;
      ASSERT_TRUE(parse_sample_header(b, h)) << n;
      EXPECT_EQ(h.source, src);
      EXPECT_EQ(h.seq, 0x0102030405060708ull + n);
      EXPECT_EQ(h.stamp_ns, -1234567890123ll - static_cast<int64_t>(n));
    }
  }
}

TEST(CdrHeader, RejectsMalformedInputWithoutReadingPastTheEnd) {
  const auto good = header_cdr(0x01, "follower_control", 7, 8, 8, false);
  SampleHeader h;
  ASSERT_TRUE(parse_sample_header(good, h));
  // Every truncation of the header part fails cleanly.
  for (size_t n = 0; n < good.size() - 16; ++n) {
    std::vector<std::byte> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(parse_sample_header(cut, h)) << n;
  }
  auto bad_len = good;
  bad_len[4] = std::byte{200};  // string length 200 > bound 31 + NUL
  EXPECT_FALSE(parse_sample_header(bad_len, h));
  auto zero_len = good;
  zero_len[4] = std::byte{0};
  EXPECT_FALSE(parse_sample_header(zero_len, h));
  auto no_nul = good;
  no_nul[8 + 16] = std::byte{'x'};  // the terminating NUL of "follower_control"
  EXPECT_FALSE(parse_sample_header(no_nul, h));
  auto bad_encap = good;
  bad_encap[1] = std::byte{0x03};  // PL_CDR (mutable types): not ours
  EXPECT_FALSE(parse_sample_header(bad_encap, h));
}

TEST(CdrHeader, ImageStamp) {
  std::vector<std::byte> b = {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}};
  const uint32_t sec = 1700000000, nsec = 123456789;
  b.resize(12);
  std::memcpy(b.data() + 4, &sec, 4);
  std::memcpy(b.data() + 8, &nsec, 4);
  int64_t t = 0;
  ASSERT_TRUE(parse_image_stamp(b, t));
  EXPECT_EQ(t, 1700000000ll * 1'000'000'000 + 123456789);
  const uint32_t bad = 1'000'000'000;
  std::memcpy(b.data() + 8, &bad, 4);
  EXPECT_FALSE(parse_image_stamp(b, t));
  b.resize(10);
  EXPECT_FALSE(parse_image_stamp(b, t));
}

// What Cyclone puts on the wire for our types parses to the header that was published.
TEST(CdrHeader, AgreesWithCycloneSerialization) {
  dds::DomainConfig dc;
  dc.domain_id = 150 + static_cast<uint32_t>(getpid() % 50);
  dc.isolated = true;
  dds::Participant p(dc);
  const auto topic = dds::topics::follower_ee_wrench();
  dds::QosOptions qo;
  qo.profile = dds::QosProfile::record;
  dds::Writer<sa_msg_Wrench> w(p, topic, qo, "follower_control");
  dds::Reader<sa_msg_Wrench> r(p, topic, qo);
  for (int k = 0; k < 20; ++k) {
    sa_msg_Wrench m{};
    m.force[0] = k;
    ASSERT_TRUE(w.publish(m, 1'000'000ll * k - 5));
  }
  int seen = 0;
  for (;;) {
    ddsi_serdata* sd[8];
    dds_sample_info_t si[8];
    const int n = dds_takecdr(r.handle(), sd, 8, si, DDS_ANY_STATE);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      std::vector<std::byte> bytes(ddsi_serdata_size(sd[i]));
      ddsi_serdata_to_ser(sd[i], 0, bytes.size(), bytes.data());
      ddsi_serdata_unref(sd[i]);
      ASSERT_GE(bytes.size(), 4u);
      EXPECT_EQ(bytes[1], std::byte{0x01}) << "our @final types go out as XCDR1 little-endian";
      SampleHeader h;
      ASSERT_TRUE(parse_sample_header(bytes, h));
      EXPECT_EQ(h.source, "follower_control");
      EXPECT_EQ(h.seq, static_cast<uint64_t>(seen + 1));
      EXPECT_EQ(h.stamp_ns, 1'000'000ll * seen - 5);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 20);
}

}  // namespace
}  // namespace sa::logger
