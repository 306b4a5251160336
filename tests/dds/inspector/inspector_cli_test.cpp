// `sa topic ...` and `sa graph` as subprocesses against a real publisher process
// (inspector_test_publisher): 1 kHz sa/follower/ee_wrench with values derived from the
// sequence number, a deliberately mismatched reader, and a type that is not in the IDL.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "sa/common/time.hpp"
#include "sa/test/support.hpp"

namespace {

using sa::test::CommandResult;

class InspectorCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    domain_ = sa::test::unique_domain();
    const std::string out = sa::test::temp_dir("inspector-pub") + "/out";
    publisher_ = new sa::test::Background(std::string(SA_TEST_PUBLISHER) + " --domain " + std::to_string(domain_) +
                                              " --rate 1000 --mismatched-reader --opaque --duration 120",
                                          out);
    ASSERT_TRUE(sa::test::wait_for([&] { return sa::test::read_file(out).find("ready") != std::string::npos; }, 10.0))
        << "the test publisher did not start";
  }
  static void TearDownTestSuite() {
    publisher_->stop(SIGTERM, 5.0);
    delete publisher_;
  }

  // Runs `sa <args> --domain D`; stdout only unless merge.
  static CommandResult sa(const std::string& args, double timeout_s = 20.0, bool merge = false) {
    return sa::test::run_command(sa::test::sa_bin() + " " + args + " --domain " + std::to_string(domain_), timeout_s,
                                 merge);
  }

  static std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }

  // The line of `text` that starts with `prefix` followed by a space, or "".
  static std::string line_starting(const std::string& text, const std::string& prefix) {
    for (const auto& l : lines(text)) {
      if (l.rfind(prefix + " ", 0) == 0) return l;
    }
    return "";
  }

  // Checks the published relation force = (0.5 s, -s, 0.25), torque = (1.5, 2.5, 0.001 s), s = seq.
  static void expect_published_wrench(const YAML::Node& n) {
    const double seq = n["header"]["seq"].as<double>();
    EXPECT_GT(seq, 0);
    EXPECT_EQ(n["header"]["source"].as<std::string>(), "test_pub");
    const double want_f[3] = {0.5 * seq, -seq, 0.25}, want_t[3] = {1.5, 2.5, 0.001 * seq};
    for (int i = 0; i < 3; ++i) {
      // Printed with 6 significant digits.
      EXPECT_NEAR(n["force"][i].as<double>(), want_f[i], 1e-5 * std::fabs(want_f[i])) << "force " << i;
      EXPECT_NEAR(n["torque"][i].as<double>(), want_t[i], 1e-5 * std::fabs(want_t[i])) << "torque " << i;
    }
    const double stamp_s = n["header"]["stamp_ns"].as<double>() * 1e-9;
    EXPECT_NEAR(stamp_s, sa::ns_to_s(sa::wall_now_ns()), 60.0) << "a wall-clock stamp";
  }

  // The number before `unit` in the last line that has one ("999.8 Hz").
  static double last_number_before(const std::string& text, const std::string& unit) {
    const std::regex re("(-?[0-9]+\\.?[0-9]*) " + unit);
    double v = std::nan("");
    for (const auto& l : lines(text)) {
      std::smatch m;
      if (std::regex_search(l, m, re)) v = std::stod(m[1]);
    }
    return v;
  }

  static uint32_t domain_;
  static sa::test::Background* publisher_;
};

uint32_t InspectorCli::domain_ = 0;
sa::test::Background* InspectorCli::publisher_ = nullptr;

TEST_F(InspectorCli, ListShowsTopicsCountsAndTheMismatchedReader) {
  const CommandResult r = sa("topic list");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string wrench = line_starting(r.output, "sa/follower/ee_wrench");
  ASSERT_FALSE(wrench.empty()) << r.output;
  EXPECT_NE(wrench.find("sa::msg::Wrench"), std::string::npos) << wrench;
  EXPECT_TRUE(std::regex_search(wrench, std::regex("Wrench +1 +1 "))) << "1 writer, 1 reader: " << wrench;
  EXPECT_NE(wrench.find("QoS MISMATCH"), std::string::npos) << wrench;
  const std::string opaque = line_starting(r.output, "test/opaque");
  EXPECT_TRUE(std::regex_search(opaque, std::regex("test::Opaque +1 +0 "))) << opaque;
  EXPECT_NE(r.output.find("sa/follower/ee_wrench: writer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reader requests reliable, writer offers best-effort"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reader durability stronger than writer's"), std::string::npos) << r.output;
}

TEST_F(InspectorCli, VerboseListShowsEachEndpointsQosAndParticipant) {
  const CommandResult r = sa("topic list --verbose");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t block = r.output.find("sa/follower/ee_wrench  [sa::msg::Wrench]  1 writer, 1 reader");
  ASSERT_NE(block, std::string::npos) << r.output;
  const std::string rest = r.output.substr(block, r.output.find("\n\n", block) - block);
  EXPECT_NE(rest.find("best-effort, keep last 1, volatile, deadline 2 ms"), std::string::npos) << rest;
  EXPECT_NE(rest.find("reliable, keep last 1, transient local"), std::string::npos) << rest;
  EXPECT_NE(rest.find("! MISMATCH W1 -> R1: reader requests reliable"), std::string::npos) << rest;
  // Cyclone's participant properties name the process (truncated to 15 characters by Linux).
  EXPECT_NE(rest.find("inspector_test_"), std::string::npos) << rest;
}

TEST_F(InspectorCli, EchoJsonFieldsEqualWhatWasPublished) {
  const CommandResult r = sa("topic echo sa/follower/ee_wrench --count 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto ls = lines(r.output);
  ASSERT_EQ(ls.size(), 3u) << r.output;
  double prev_seq = 0;
  for (const auto& l : ls) {
    const YAML::Node n = YAML::Load(l);  // JSON is YAML: an independent parser
    expect_published_wrench(n);
    EXPECT_GT(n["header"]["seq"].as<double>(), prev_seq);
    prev_seq = n["header"]["seq"].as<double>();
  }
}

TEST_F(InspectorCli, EchoYamlAndCsvSelections) {
  const CommandResult y = sa("topic echo sa/follower/ee_wrench --count 2");
  ASSERT_EQ(y.exit_code, 0) << y.output;
  const auto docs = YAML::LoadAll(y.output);
  size_t samples = 0;
  for (const auto& d : docs) {
    if (d.IsNull()) continue;  // after the last ---
    expect_published_wrench(d);
    ++samples;
  }
  EXPECT_EQ(samples, 2u) << y.output;

  const CommandResult c = sa("topic echo sa/follower/ee_wrench --count 2 --csv --field header.seq --field force[1]");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto ls = lines(c.output);
  ASSERT_EQ(ls.size(), 3u) << c.output;
  EXPECT_EQ(ls[0], "header.seq,force[1]");
  for (size_t i = 1; i < 3; ++i) {
    const auto comma = ls[i].find(',');
    const double seq = std::stod(ls[i].substr(0, comma));
    EXPECT_NEAR(std::stod(ls[i].substr(comma + 1)), -seq, 1e-5 * seq) << ls[i];
  }
}

TEST_F(InspectorCli, HzOfTheOneKilohertzTopic) {
  const CommandResult r = sa("topic hz sa/follower/ee_wrench --duration 3 --window 2000");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double hz = last_number_before(r.output, "Hz");
  // Stated tolerance: 1000 Hz +- 5 % (the publisher keeps an absolute schedule; best-effort
  // loopback may drop a few samples on a loaded machine).
  EXPECT_NEAR(hz, 1000.0, 50.0) << r.output;
  EXPECT_NE(r.output.find("[final,"), std::string::npos) << r.output;
}

TEST_F(InspectorCli, DelayIsPositiveAndPlausible) {
  const CommandResult r = sa("topic delay sa/follower/ee_wrench --duration 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string last = lines(r.output).back();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(last, m, std::regex("mean (-?[0-9.]+) ms  p50 (-?[0-9.]+) ms  p99 (-?[0-9.]+) ms")))
      << r.output;
  const double mean = std::stod(m[1]), p50 = std::stod(m[2]), p99 = std::stod(m[3]);
  // Same host, same clock: publication to arrival takes microseconds to a few milliseconds.
  EXPECT_GT(p50, 0.0);
  EXPECT_GT(mean, 0.0);
  EXPECT_LT(p50, 20.0);
  EXPECT_GE(p99, p50);
}

TEST_F(InspectorCli, BandwidthIsRateTimesTheSerializedSize) {
  // Serialized Wrench with source "test_pub": 4 header + 4 length + 9 chars + 3 pad
  // + 8 seq + 8 stamp + 48 force/torque = 84 bytes.
  const CommandResult r = sa("topic bw sa/follower/ee_wrench --duration 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string last = lines(r.output).back();
  EXPECT_NE(last.find("mean 84 B  min 84 B  max 84 B"), std::string::npos) << last;
  const double kbps = last_number_before(r.output, "kB/s");
  EXPECT_NEAR(kbps, 84.0, 84.0 * 0.05) << last;
}

TEST_F(InspectorCli, UnknownTypePrintsItsHexDump) {
  const CommandResult r = sa("topic echo test/opaque --once");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 4 header + magic 4 + (4 + 10) label + 2 pad + 4 count + 16 doubles = 44 bytes.
  EXPECT_NE(r.output.find("type: test::Opaque\nsize: 44\nhex: |\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0000  00 01 00 00 01 ee ff c0  0a 00 00 00 69 6e 73 70"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("|............insp|"), std::string::npos) << r.output;
  const CommandResult j = sa("topic echo test/opaque --once --json");
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const YAML::Node n = YAML::Load(j.output);
  EXPECT_EQ(n["type"].as<std::string>(), "test::Opaque");
  EXPECT_EQ(n["size"].as<int>(), 44);
  EXPECT_EQ(n["hex"].as<std::string>().substr(0, 40), "0001000001eeffc00a000000696e73706563746f");
}

TEST_F(InspectorCli, UnknownTopicListsNearMatches) {
  const CommandResult r = sa("topic echo sa/follower/ee_wrenc --once", 20.0, true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("did you mean: sa/follower/ee_wrench"), std::string::npos) << r.output;
}

TEST_F(InspectorCli, BadFieldIsAUsageError) {
  const CommandResult r = sa("topic echo sa/follower/ee_wrench --once --field force[5]", 20.0, true);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("index 5 is out of range for 'force' (double[3])"), std::string::npos) << r.output;
}

TEST_F(InspectorCli, EmptyDomainSaysWhereItSearched) {
  // A domain no test uses (tests take 100..219).
  const uint32_t empty = 225 + static_cast<uint32_t>(getpid()) % 8;
  const CommandResult r = sa::test::run_command(
      sa::test::sa_bin() + " topic list --wait 1 --domain " + std::to_string(empty), 20.0, true);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("no DDS participants found on domain " + std::to_string(empty)), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--domain N"), std::string::npos) << r.output;
}

TEST_F(InspectorCli, GraphShowsANonProjectParticipantWithItsTopics) {
  const CommandResult r = sa("graph");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no component status on sa/status"), std::string::npos) << r.output;
  const size_t p = r.output.find("inspector_test_");
  ASSERT_NE(p, std::string::npos) << r.output;
  EXPECT_NE(r.output.find("writes sa/follower/ee_wrench, test/opaque", p), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reads  sa/follower/ee_wrench", p), std::string::npos) << r.output;
}

}  // namespace
