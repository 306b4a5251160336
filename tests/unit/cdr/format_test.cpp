// YAML/JSON/CSV output and field selection of decoded samples. Expected texts are written
// out by hand from the sample's values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cdr_test_writer.hpp"
#include "sa/cdr/cdr.hpp"
#include "sa/common/error.hpp"

namespace {

using sa::cdr::Format;
using sa::cdr::SampleFormatter;
using sa::cdr::Schema;
using sa::cdr::test::CdrWriter;

const char* kIdl = R"(
module m {
  enum Phase { FREE, CONTACT };
  struct Header { string<31> source; uint64 seq; int64 stamp_ns; };
  struct Param { string key; double value; };
  struct Sample {
    Header header;
    double q[3];
    Phase phase;
    boolean ok;
    sequence<Param> params;
    sequence<string> names;
    float ratio;
  };
};
)";

std::vector<std::byte> sample_bytes(double q0, const std::string& source = "ctl") {
  CdrWriter w;
  w.str(source).u64(12).i64(-5);
  w.f64(q0).f64(0.123456789).f64(1e-20);
  w.u32(1).boolean(true);
  w.u32(2).str("k1").f64(1.5).str("k,2").f64(-2);
  w.u32(2).str("a").str("b c");
  w.f32(0.25f);
  return w.bytes();
}

class FormatTest : public ::testing::Test {
 protected:
  Schema schema{kIdl};
  const sa::cdr::Type& type = schema.get("m::Sample");
  sa::cdr::Value v = sa::cdr::decode(type, sample_bytes(1.0 / 3.0));
};

TEST_F(FormatTest, YamlWholeSample) {
  EXPECT_EQ(sa::cdr::to_yaml(v),
            "header:\n"
            "  source: ctl\n"
            "  seq: 12\n"
            "  stamp_ns: -5\n"
            "q: [0.333333, 0.123457, 1e-20]\n"
            "phase: CONTACT\n"
            "ok: true\n"
            "params:\n"
            "  - key: k1\n"
            "    value: 1.5\n"
            "  - key: \"k,2\"\n"
            "    value: -2\n"
            "names: [a, \"b c\"]\n"
            "ratio: 0.25\n");
}

TEST_F(FormatTest, JsonWholeSampleIsOneLine) {
  EXPECT_EQ(sa::cdr::to_json(v),
            "{\"header\":{\"source\":\"ctl\",\"seq\":12,\"stamp_ns\":-5},\"q\":[0.333333,0.123457,1e-20],"
            "\"phase\":\"CONTACT\",\"ok\":true,\"params\":[{\"key\":\"k1\",\"value\":1.5},{\"key\":\"k,2\",\"value\":-2}],"
            "\"names\":[\"a\",\"b c\"],\"ratio\":0.25}");
}

TEST_F(FormatTest, PrecisionOption) {
  sa::cdr::FormatOptions o;
  o.precision = 12;
  SampleFormatter f(type, Format::json, {"q[0]"}, o);
  EXPECT_EQ(f.format(v), "{\"q[0]\":0.333333333333}\n");
}

TEST_F(FormatTest, SelectionInEveryFormat) {
  const std::vector<std::string> fields = {"header.stamp_ns", "q[1]", "q", "params[1].key", "params[5].key"};
  SampleFormatter y(type, Format::yaml, fields);
  EXPECT_EQ(y.format(v),
            "header.stamp_ns: -5\n"
            "q[1]: 0.123457\n"
            "q: [0.333333, 0.123457, 1e-20]\n"
            "params[1].key: \"k,2\"\n"
            "params[5].key: null\n");
  SampleFormatter j(type, Format::json, fields);
  EXPECT_EQ(j.format(v),
            "{\"header.stamp_ns\":-5,\"q[1]\":0.123457,\"q\":[0.333333,0.123457,1e-20],\"params[1].key\":\"k,2\","
            "\"params[5].key\":null}\n");
  SampleFormatter c(type, Format::csv, fields);
  EXPECT_EQ(c.header(), "header.stamp_ns,q[1],q,params[1].key,params[5].key\n");
  EXPECT_EQ(c.format(v), "-5,0.123457,\"[0.333333,0.123457,1e-20]\",\"k,2\",\n");
}

TEST_F(FormatTest, CsvWholeSampleFlattensStructs) {
  SampleFormatter c(type, Format::csv);
  EXPECT_EQ(c.header(), "header.source,header.seq,header.stamp_ns,q,phase,ok,params,names,ratio\n");
  EXPECT_EQ(c.format(v),
            "ctl,12,-5,\"[0.333333,0.123457,1e-20]\",CONTACT,true,"
            "\"[{\"\"key\"\":\"\"k1\"\",\"\"value\"\":1.5},{\"\"key\"\":\"\"k,2\"\",\"\"value\"\":-2}]\","
            "\"[\"\"a\"\",\"\"b c\"\"]\",0.25\n");
  sa::cdr::FormatOptions o;
  o.csv_expand_arrays = true;
  SampleFormatter e(type, Format::csv, {"header.seq", "q"}, o);
  EXPECT_EQ(e.header(), "header.seq,q[0],q[1],q[2]\n");
  EXPECT_EQ(e.format(v), "12,0.333333,0.123457,1e-20\n");
}

TEST_F(FormatTest, BadFieldsAreConfigErrorsNamingTheMembers) {
  try {
    SampleFormatter f(type, Format::yaml, {"header.stamp"});
    FAIL();
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("m::Header has no member 'stamp' (members: source, seq, stamp_ns)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(SampleFormatter(type, Format::yaml, {"q[3]"}), sa::ConfigError) << "array has 3 elements";
  EXPECT_THROW(SampleFormatter(type, Format::yaml, {"ok[0]"}), sa::ConfigError);
  EXPECT_THROW(SampleFormatter(type, Format::yaml, {"q[x]"}), sa::ConfigError);
  EXPECT_THROW(SampleFormatter(type, Format::yaml, {"header..seq"}), sa::ConfigError);
  EXPECT_THROW(SampleFormatter(type, Format::yaml, {""}), sa::ConfigError);
  EXPECT_NO_THROW(SampleFormatter(type, Format::yaml, {"params[1000].value"})) << "sequences are unbounded";
}

TEST_F(FormatTest, NonFiniteNumbersPerFormat) {
  sa::cdr::Value w = sa::cdr::decode(type, sample_bytes(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(SampleFormatter(type, Format::json, {"q[0]"}).format(w), "{\"q[0]\":null}\n");
  EXPECT_EQ(SampleFormatter(type, Format::yaml, {"q[0]"}).format(w), "q[0]: .nan\n");
  sa::cdr::Value inf = sa::cdr::decode(type, sample_bytes(-std::numeric_limits<double>::infinity()));
  EXPECT_EQ(SampleFormatter(type, Format::yaml, {"q[0]"}).format(inf), "q[0]: -.inf\n");
  EXPECT_EQ(SampleFormatter(type, Format::csv, {"q[0]"}).format(inf), "-inf\n");
}

TEST_F(FormatTest, LongArraysAreTruncatedOnRequest) {
  Schema s("struct B { sequence<octet> data; };");
  CdrWriter w;
  w.u32(100);
  for (int i = 0; i < 100; ++i) w.u8(static_cast<uint8_t>(i));
  const auto b = sa::cdr::decode(s.get("B"), w.bytes());
  sa::cdr::FormatOptions o;
  o.max_elements = 3;
  EXPECT_EQ(sa::cdr::to_yaml(b, o), "data: [0, 1, 2, \"... 97 more\"]\n");
  EXPECT_EQ(sa::cdr::to_json(b, o), "{\"data\":[0,1,2,\"... 97 more\"]}");
}

TEST_F(FormatTest, StringsAreQuotedWhereTheFormatNeedsIt) {
  // YAML keywords and numbers-as-strings must stay strings.
  for (const char* s : {"true", "null", "12", "", "a: b", "-x"}) {
    auto w = sa::cdr::decode(type, sample_bytes(0, s));
    const std::string y = SampleFormatter(type, Format::yaml, {"header.source"}).format(w);
    EXPECT_EQ(y, "header.source: " + sa::cdr::json_quote(s) + "\n");
  }
  EXPECT_EQ(sa::cdr::json_quote("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\n\\u0001\"");
  EXPECT_EQ(sa::cdr::json_quote("caf\xc3\xa9"), "\"caf\xc3\xa9\"") << "valid UTF-8 is kept";
  EXPECT_EQ(sa::cdr::json_quote("x\xff\xc3"), "\"x\xef\xbf\xbd\xef\xbf\xbd\"") << "invalid UTF-8 becomes U+FFFD";
  EXPECT_EQ(sa::cdr::csv_cell("a\"b"), "\"a\"\"b\"");
  EXPECT_EQ(sa::cdr::csv_cell("plain"), "plain");
}

TEST(HexDump, LayoutAndTruncation) {
  std::vector<std::byte> b;
  for (int i = 0; i < 20; ++i) b.push_back(static_cast<std::byte>(0x41 + i));
  EXPECT_EQ(sa::cdr::hex_dump(b),
            "0000  41 42 43 44 45 46 47 48  49 4a 4b 4c 4d 4e 4f 50  |ABCDEFGHIJKLMNOP|\n"
            "0010  51 52 53 54                                       |QRST|\n");
  EXPECT_EQ(sa::cdr::hex_dump(b, 4), "0000  41 42 43 44                                       |ABCD|\n... 16 more bytes\n");
  EXPECT_EQ(sa::cdr::hex_string(b, 3), "414243");
}

}  // namespace
