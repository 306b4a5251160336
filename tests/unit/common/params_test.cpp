#include "sa/common/params.hpp"

#include <gtest/gtest.h>

namespace {

sa::Params load(const std::string& text) {
  static YAML::Node root;  // keep nodes alive for the Params
  root = YAML::Load(text);
  return sa::Params(root, "component 'x'", "deployment/x.yaml");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const sa::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, ReadsTypedValuesAndDefaults) {
  auto p = load("a: 1.5\nn: 3\nflag: true\nname: shared\nv: [1, 2, 3]\n");
  EXPECT_DOUBLE_EQ(p.get("a", 0.0), 1.5);
  EXPECT_DOUBLE_EQ(p.get("missing", 4.0), 4.0);
  EXPECT_EQ(p.get_int("n", 0), 3);
  EXPECT_TRUE(p.get_bool("flag", false));
  EXPECT_EQ(p.get_string("name", "", {"unilateral", "bilateral", "shared"}), "shared");
  EXPECT_EQ(p.get_list("v", {}, 3), (std::vector<double>{1, 2, 3}));
  EXPECT_NO_THROW(p.finish());
}

TEST(Params, OutOfRangeNamesKeyValueAndLine) {
  auto p = load("k_q: 1\nd_q: -1\n");
  const std::string e = error_of([&] { p.get("d_q", 1.0, 0.0); });
  EXPECT_NE(e.find("deployment/x.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'d_q'"), std::string::npos) << e;
  EXPECT_NE(e.find("-1"), std::string::npos) << e;
}

TEST(Params, UnknownKeyIsAnErrorWithLine) {
  auto p = load("gain: 2\ngian: 3\n");
  p.get("gain", 1.0);
  const std::string e = error_of([&] { p.finish(); });
  EXPECT_NE(e.find("unknown parameter 'gian'"), std::string::npos) << e;
  EXPECT_NE(e.find("deployment/x.yaml:2"), std::string::npos) << e;
}

TEST(Params, WrongTypesAndSizesAreErrors) {
  auto p = load("a: fast\nv: [1, 2]\nm: shard\nb: maybe\n");
  EXPECT_NE(error_of([&] { p.get("a", 0.0); }).find("not a number"), std::string::npos);
  EXPECT_NE(error_of([&] { p.get_list("v", {}, 7); }).find("expected 7"), std::string::npos);
  EXPECT_NE(error_of([&] { p.get_string("m", "", {"shared", "bilateral"}); }).find("must be one of"),
            std::string::npos);
  EXPECT_NE(error_of([&] { p.get_bool("b", false); }).find("true or false"), std::string::npos);
}

TEST(Params, ScalarBroadcastsToVector) {
  auto p = load("k: 5\n");
  auto v = p.get_vector<7>("k", Eigen::Matrix<double, 7, 1>::Zero(), 0.0);
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(v[i], 5.0);
}

TEST(Params, YamlSyntaxErrorHasFileLineColumn) {
  const std::string path = "/tmp/sa_params_test_bad.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("a: 1\nb: [1, 2\n", f);
  std::fclose(f);
  const std::string e = error_of([&] { sa::load_yaml_file(path); });
  EXPECT_NE(e.find(path + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

}  // namespace
