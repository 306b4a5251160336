// CDR decoding against bytes built by an independent test encoder (cdr_test_writer.hpp):
// every kind, both byte orders, XCDR1 and XCDR2 layout rules, and malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdr_test_writer.hpp"
#include "sa/cdr/decode.hpp"

namespace {

using sa::cdr::DecodeError;
using sa::cdr::Schema;
using sa::cdr::Value;
using sa::cdr::test::CdrWriter;

const char* kIdl = R"(
module t {
  enum E { A, B, C };
  @final struct Inner { octet o; double d; };
  @final struct S {
    boolean b; char c; int8 i8; uint8 u8; int16 i16; uint16 u16; int32 i32; uint32 u32;
    int64 i64; uint64 u64; float f; double d;
    string s; string<5> bs;
    E e;
    double arr[3];
    sequence<int16> seq;
    sequence<string, 4> strs;
    sequence<Inner> inners;
    Inner inner;
    long m[2][2];
  };
  @appendable struct App { long a; };
  @appendable struct App2 { long a; double extra; };
  @final struct WithApp { App app; octet tail; };
};
)";

// Writes the reference S sample. In XCDR2 (`xcdr2`), collections of non-primitive
// elements carry a DHEADER.
void write_s(CdrWriter& w, bool xcdr2) {
  w.boolean(true).u8('x').i8(-5).u8(250).i16(-30000).u16(60000).i32(-2000000000).u32(4000000000u);
  w.i64(-9000000000000000000LL).u64(18000000000000000000ULL).f32(1.5f).f64(-2.25e-7);
  w.str("hello").str("abc");
  w.u32(2);  // E::C
  w.f64(1.0).f64(2.0).f64(3.0);
  w.u32(3).i16(1).i16(-2).i16(3);
  size_t dh = xcdr2 ? w.begin_dheader() : 0;
  w.u32(2).str("one").str("");
  if (xcdr2) w.end_dheader(dh);
  dh = xcdr2 ? w.begin_dheader() : 0;
  w.u32(2).u8(1).f64(0.5).u8(2).f64(-0.5);
  if (xcdr2) w.end_dheader(dh);
  w.u8(9).f64(99.0);
  w.i32(11).i32(12).i32(21).i32(22);
}

void expect_s(const Value& v, const Schema& schema) {
  ASSERT_EQ(v.type, schema.find("t::S"));
  EXPECT_EQ(v.member("b")->as_bool(), true);
  EXPECT_EQ(v.member("c")->as_string(), "x");
  EXPECT_EQ(v.member("i8")->as_int(), -5);
  EXPECT_EQ(v.member("u8")->as_uint(), 250u);
  EXPECT_EQ(v.member("i16")->as_int(), -30000);
  EXPECT_EQ(v.member("u16")->as_uint(), 60000u);
  EXPECT_EQ(v.member("i32")->as_int(), -2000000000);
  EXPECT_EQ(v.member("u32")->as_uint(), 4000000000u);
  EXPECT_EQ(v.member("i64")->as_int(), -9000000000000000000LL);
  EXPECT_EQ(v.member("u64")->as_uint(), 18000000000000000000ULL);
  EXPECT_EQ(v.member("f")->as_double(), 1.5);
  EXPECT_EQ(v.member("d")->as_double(), -2.25e-7);
  EXPECT_EQ(v.member("s")->as_string(), "hello");
  EXPECT_EQ(v.member("bs")->as_string(), "abc");
  EXPECT_EQ(v.member("e")->as_int(), 2);
  ASSERT_EQ(v.member("arr")->size(), 3u);
  EXPECT_EQ((*v.member("arr"))[2].as_double(), 3.0);
  ASSERT_EQ(v.member("seq")->size(), 3u);
  EXPECT_EQ((*v.member("seq"))[1].as_int(), -2);
  ASSERT_EQ(v.member("strs")->size(), 2u);
  EXPECT_EQ((*v.member("strs"))[0].as_string(), "one");
  EXPECT_EQ((*v.member("strs"))[1].as_string(), "");
  ASSERT_EQ(v.member("inners")->size(), 2u);
  EXPECT_EQ((*v.member("inners"))[1].member("o")->as_uint(), 2u);
  EXPECT_EQ((*v.member("inners"))[1].member("d")->as_double(), -0.5);
  EXPECT_EQ(v.member("inner")->member("d")->as_double(), 99.0);
  const Value& m = *v.member("m");
  ASSERT_EQ(m.size(), 2u);
  ASSERT_EQ(m[1].size(), 2u);
  EXPECT_EQ(m[0][1].as_int(), 12);
  EXPECT_EQ(m[1][0].as_int(), 21);
}

std::string decode_error(const sa::cdr::Type& t, const std::vector<std::byte>& b) {
  try {
    sa::cdr::decode(t, b);
  } catch (const DecodeError& e) {
    return e.what();
  }
  return "";
}

TEST(CdrDecode, EveryKindXcdr1LittleEndian) {
  Schema schema(kIdl);
  CdrWriter w(0x0001);
  write_s(w, false);
  expect_s(sa::cdr::decode(schema.get("t::S"), w.bytes()), schema);
}

TEST(CdrDecode, EveryKindXcdr1BigEndian) {
  Schema schema(kIdl);
  CdrWriter w(0x0000);
  write_s(w, false);
  expect_s(sa::cdr::decode(schema.get("t::S"), w.bytes()), schema);
}

TEST(CdrDecode, EveryKindXcdr2PlainWithDheadersAndFourByteAlignment) {
  Schema schema(kIdl);
  CdrWriter w(0x0007);
  write_s(w, true);
  expect_s(sa::cdr::decode(schema.get("t::S"), w.bytes()), schema);
  CdrWriter be(0x0006);
  write_s(be, true);
  expect_s(sa::cdr::decode(schema.get("t::S"), be.bytes()), schema);
}

TEST(CdrDecode, PaddingIsSkippedByAlignmentRules) {
  Schema schema(kIdl);
  const auto& inner = schema.get("t::Inner");
  // XCDR1: the double sits at payload offset 8; bytes 1..7 are padding (garbage here).
  std::vector<std::byte> b = {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}, std::byte{7}};
  for (int i = 0; i < 7; ++i) b.push_back(std::byte{0xee});
  const double d = 6.5;
  unsigned char raw[8];
  std::memcpy(raw, &d, 8);
  for (unsigned char c : raw) b.push_back(std::byte{c});
  Value v = sa::cdr::decode(inner, b);
  EXPECT_EQ(v.member("o")->as_uint(), 7u);
  EXPECT_EQ(v.member("d")->as_double(), 6.5);
  // XCDR2: 8-byte values align to 4 only, so the same struct is 12 payload bytes.
  CdrWriter w2(0x0007);
  w2.u8(7).f64(6.5);
  EXPECT_EQ(w2.payload_size(), 12u);
  EXPECT_EQ(sa::cdr::decode(inner, w2.bytes()).member("d")->as_double(), 6.5);
}

TEST(CdrDecode, AppendableTypesSkipUnknownTrailingMembers) {
  Schema schema(kIdl);
  // A newer writer (App2) in XCDR2 delimited encoding; the reader's IDL has App only.
  CdrWriter w(0x0009);
  const size_t dh = w.begin_dheader();
  w.i32(42).f64(3.0);
  w.end_dheader(dh);
  Value v = sa::cdr::decode(schema.get("t::App"), w.bytes());
  EXPECT_EQ(v.member("a")->as_int(), 42);
  // A nested appendable struct inside a final one (XCDR2 plain): DHEADER before App only.
  CdrWriter n(0x0007);
  const size_t dh2 = n.begin_dheader();
  n.i32(-1).f64(7.0);  // App2 layout: extra member to skip
  n.end_dheader(dh2);
  n.u8(5);
  Value wa = sa::cdr::decode(schema.get("t::WithApp"), n.bytes());
  EXPECT_EQ(wa.member("app")->member("a")->as_int(), -1);
  EXPECT_EQ(wa.member("tail")->as_uint(), 5u);
  // XCDR1: appendable is laid out as final (no DHEADER).
  CdrWriter x1(0x0001);
  x1.i32(8).u8(1);
  Value v1 = sa::cdr::decode(schema.get("t::WithApp"), x1.bytes());
  EXPECT_EQ(v1.member("app")->member("a")->as_int(), 8);
  EXPECT_EQ(v1.member("tail")->as_uint(), 1u);
}

TEST(CdrDecode, EveryTruncationIsAnError) {
  Schema schema(kIdl);
  const auto& s = schema.get("t::S");
  for (uint16_t id : {uint16_t{0x0001}, uint16_t{0x0007}}) {
    CdrWriter w(id);
    write_s(w, id == 0x0007);
    const auto& full = w.bytes();
    ASSERT_NO_THROW(sa::cdr::decode(s, full));
    for (size_t n = 0; n < full.size(); ++n) {
      std::vector<std::byte> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_THROW(sa::cdr::decode(s, cut), DecodeError) << "prefix of " << n << " bytes, encoding " << id;
    }
  }
}

TEST(CdrDecode, BogusLengthsAndValuesAreErrorsNamingTheField) {
  Schema schema(kIdl);
  const auto& s = schema.get("t::S");
  auto prefix = [](CdrWriter& w) {
    w.boolean(true).u8('x').i8(0).u8(0).i16(0).u16(0).i32(0).u32(0).i64(0).u64(0).f32(0).f64(0);
  };
  {
    CdrWriter w;
    prefix(w);
    w.u32(0x7fffffff);  // string length far past the end
    const std::string e = decode_error(s, w.bytes());
    EXPECT_NE(e.find("string length 2147483647 runs past the end"), std::string::npos) << e;
    EXPECT_NE(e.find("at 's'"), std::string::npos) << e;
  }
  {
    CdrWriter w;
    prefix(w);
    w.u32(3).u8('a').u8('b').u8('c');  // no NUL
    EXPECT_NE(decode_error(s, w.bytes()).find("not NUL-terminated"), std::string::npos);
  }
  {
    CdrWriter w;
    prefix(w);
    w.str("ok").str("toolong");  // string<5>
    EXPECT_NE(decode_error(s, w.bytes()).find("7 characters exceeds its bound 5"), std::string::npos);
  }
  {
    CdrWriter w;
    prefix(w);
    w.str("").str("").u32(0).f64(0).f64(0).f64(0);
    w.u32(0xffffffffu);  // sequence<int16> count that cannot fit
    const std::string e = decode_error(s, w.bytes());
    EXPECT_NE(e.find("sequence of 4294967295 elements"), std::string::npos) << e;
  }
  {
    CdrWriter w;
    prefix(w);
    w.str("").str("").u32(0).f64(0).f64(0).f64(0).u32(0);
    w.u32(5);  // sequence<string, 4>
    for (int i = 0; i < 5; ++i) w.str("z");
    const std::string e = decode_error(s, w.bytes());
    EXPECT_NE(e.find("sequence length 5 exceeds its bound 4"), std::string::npos) << e;
    EXPECT_NE(e.find("at 'strs'"), std::string::npos) << e;
  }
  {
    CdrWriter w;
    w.u8(2);  // boolean must be 0 or 1
    const std::string e = decode_error(s, w.bytes());
    EXPECT_NE(e.find("invalid boolean value 2"), std::string::npos) << e;
    EXPECT_NE(e.find("at 'b'"), std::string::npos) << e;
  }
  {
    CdrWriter w;
    write_s(w, false);
    w.u64(0);  // 8 unread bytes: not an S
    const std::string e = decode_error(s, w.bytes());
    EXPECT_NE(e.find("8 bytes left after a complete t::S"), std::string::npos) << e;
    sa::cdr::DecodeOptions o;
    o.allow_trailing = true;
    EXPECT_NO_THROW(sa::cdr::decode(s, w.bytes(), o));
  }
  {
    CdrWriter w;
    write_s(w, false);
    w.pad4();
    w.u8(0).u8(0).u8(0);  // up to 3 padding bytes are fine
    EXPECT_NO_THROW(sa::cdr::decode(s, w.bytes()));
  }
  {
    CdrWriter w(0x0007);
    const auto& inner = schema.get("t::WithApp");
    w.u32(1000).i32(1);  // DHEADER past the end
    EXPECT_NE(decode_error(inner, w.bytes()).find("DHEADER says 1000 bytes"), std::string::npos);
  }
}

TEST(CdrDecode, EncapsulationHeaders) {
  Schema schema(kIdl);
  const auto& app = schema.get("t::App");
  EXPECT_NE(decode_error(app, {std::byte{0}, std::byte{1}}).find("shorter than the 4-byte"), std::string::npos);
  EXPECT_NE(decode_error(app, {std::byte{0}, std::byte{3}, std::byte{0}, std::byte{0}}).find("@mutable"),
            std::string::npos);
  EXPECT_NE(decode_error(app, {std::byte{0x12}, std::byte{0x34}, std::byte{0}, std::byte{0}}).find("not CDR"),
            std::string::npos);
  const auto e = sa::cdr::read_encapsulation(std::vector<std::byte>{std::byte{0}, std::byte{9}, std::byte{0}, std::byte{2}});
  EXPECT_TRUE(e.delimited);
  EXPECT_TRUE(e.little_endian);
  EXPECT_EQ(e.version, sa::cdr::EncodingVersion::xcdr2);
  EXPECT_EQ(e.options, 2);
  Schema mut("@mutable struct M { long a; };");
  CdrWriter w;
  w.i32(1);
  EXPECT_NE(decode_error(mut.get("M"), w.bytes()).find("cannot be decoded"), std::string::npos);
}

TEST(CdrDecode, EnumValueOutsideTheEnumeratorsIsKeptAsNumber) {
  Schema schema("enum E { A, B }; struct S { E e; };");
  CdrWriter w;
  w.u32(7);
  Value v = sa::cdr::decode(schema.get("S"), w.bytes());
  EXPECT_EQ(v.member("e")->as_int(), 7);
  EXPECT_EQ(v.member("e")->type->enumerator_name(7), "");
}

TEST(CdrDecode, RandomBytesNeverCrash) {
  Schema schema(kIdl);
  const std::vector<const sa::cdr::Type*> types = {&schema.get("t::S"), &schema.get("t::Inner"),
                                                   &schema.get("t::WithApp"), &schema.get("t::App")};
  std::mt19937 rng(20240607);
  CdrWriter ref(0x0001);
  write_s(ref, false);
  CdrWriter ref2(0x0007);
  write_s(ref2, true);
  int decoded = 0, rejected = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<std::byte> b;
    if (iter % 2 == 0) {
      // Random payload behind a valid header.
      const uint16_t ids[] = {0x0000, 0x0001, 0x0006, 0x0007, 0x0008, 0x0009};
      const uint16_t id = ids[rng() % 6];
      b = {std::byte(id >> 8), std::byte(id & 0xff), std::byte{0}, std::byte{0}};
      const size_t n = rng() % 160;
      for (size_t i = 0; i < n; ++i) {
        // Mostly small bytes so that lengths are sometimes plausible.
        b.push_back(static_cast<std::byte>(rng() % 4 == 0 ? rng() : rng() % 4));
      }
    } else {
      // A valid sample with a few bytes changed.
      b = (iter % 4 == 1 ? ref : ref2).bytes();
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<std::byte>(rng());
    }
    for (const auto* t : types) {
      try {
        Value v = sa::cdr::decode(*t, b);
        ++decoded;
      } catch (const DecodeError&) {
        ++rejected;
      }
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(decoded, 0) << "some mutations (e.g. in double values) still decode";
}

}  // namespace
