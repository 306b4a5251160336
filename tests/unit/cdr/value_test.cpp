// Field paths: parsing, static resolution against a type, selection in a decoded value.
#include <gtest/gtest.h>

#include "cdr_test_writer.hpp"
#include "sa/cdr/decode.hpp"
#include "sa/common/error.hpp"

namespace {

using sa::cdr::FieldPath;
using sa::cdr::Kind;

TEST(FieldPath, ParsesMembersAndIndices) {
  const FieldPath p = FieldPath::parse("a.b[2][10].c");
  ASSERT_EQ(p.steps().size(), 4u);
  EXPECT_EQ(p.steps()[0].member, "a");
  EXPECT_FALSE(p.steps()[0].index);
  EXPECT_EQ(p.steps()[1].member, "b");
  EXPECT_EQ(*p.steps()[1].index, 2u);
  EXPECT_EQ(p.steps()[2].member, "");
  EXPECT_EQ(*p.steps()[2].index, 10u);
  EXPECT_EQ(p.steps()[3].member, "c");
  EXPECT_EQ(p.text(), "a.b[2][10].c");
  for (const char* bad : {"", ".a", "a.", "a[", "a[]", "a[-1]", "a]", "a b", "[0]"}) {
    EXPECT_THROW(FieldPath::parse(bad), sa::ConfigError) << bad;
  }
}

TEST(FieldPath, ResolvesAndSelectsInMultiDimensionalArrays) {
  sa::cdr::Schema s("struct P { long id; }; struct S { double m[2][3]; sequence<P> ps; };");
  const auto& t = s.get("S");
  EXPECT_EQ(FieldPath::parse("m[1][2]").resolve(t).kind, Kind::float64);
  EXPECT_EQ(FieldPath::parse("m[1]").resolve(t).kind, Kind::array);
  EXPECT_THROW(FieldPath::parse("m[1][3]").resolve(t), sa::ConfigError);
  EXPECT_THROW(FieldPath::parse("m[2]").resolve(t), sa::ConfigError);
  EXPECT_EQ(FieldPath::parse("ps[4].id").resolve(t).kind, Kind::int32);
  sa::cdr::test::CdrWriter w;
  for (int i = 0; i < 6; ++i) w.f64(10.0 * (i / 3) + i % 3);  // m[r][c] = 10 r + c
  w.u32(2).i32(7).i32(8);
  const auto v = sa::cdr::decode(t, w.bytes());
  EXPECT_EQ(FieldPath::parse("m[1][2]").select(v)->as_double(), 12.0);
  EXPECT_EQ(FieldPath::parse("m[0][1]").select(v)->as_double(), 1.0);
  EXPECT_EQ(FieldPath::parse("ps[1].id").select(v)->as_int(), 8);
  EXPECT_EQ(FieldPath::parse("ps[2].id").select(v), nullptr) << "past the sequence's length";
}

TEST(Value, NumericViewsAndTypeErrors) {
  sa::cdr::Schema s("struct S { boolean b; string t; uint16 u; };");
  sa::cdr::test::CdrWriter w;
  w.boolean(true).str("x").u16(65535);
  const auto v = sa::cdr::decode(s.get("S"), w.bytes());
  EXPECT_EQ(v.member("b")->as_double(), 1.0);
  EXPECT_EQ(v.member("u")->as_int(), 65535);
  EXPECT_EQ(v.member("nope"), nullptr);
  EXPECT_THROW(v.member("t")->as_double(), sa::RuntimeError);
  EXPECT_THROW(v.member("u")->as_string(), sa::RuntimeError);
  EXPECT_THROW(v.as_double(), sa::RuntimeError) << "a struct is not a number";
}

}  // namespace
