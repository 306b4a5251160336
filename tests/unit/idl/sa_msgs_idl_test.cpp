// idl/sa_msgs.idl follows the IDL 4 identifier rules that other vendors' generators enforce,
// and its wire layout is that of the IDL the existing recordings carry
// (sa_msgs_pre_idl4.idl: idl/sa_msgs.idl before it was made IDL 4 clean). No Java needed:
// fastddsgen_test runs Fast DDS's generator itself where it is installed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "sa/cdr/types.hpp"
#include "sa/common/error.hpp"

namespace {

using sa::cdr::Kind;
using sa::cdr::Schema;
using sa::cdr::Type;

std::string read_source(const std::string& rel) {
  const char* src = std::getenv("SA_SOURCE_DIR");
  std::ifstream in(std::string(src ? src : ".") + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kIdl = "idl/sa_msgs.idl";
const std::string kRecorded = "tests/unit/idl/sa_msgs_pre_idl4.idl";

// Nested types renamed for IDL 4 (none of them is a topic type): recorded name -> current name.
const std::map<std::string, std::string> kRenamed = {
    {"sa::msg::Header", "sa::msg::SampleHeader"}, {"foxglove::Pose", "foxglove::Pose3"},
    {"foxglove::Color", "foxglove::ColorRGBA"}};

// "" when a and b serialize alike: kinds, bounds, extensibility, members (names, keys, order)
// and enumerators; names of nested struct and enum types may differ. Else where they differ.
std::string layout_difference(const Type& a, const Type& b, const std::string& path) {
  if (a.kind != b.kind) return path + ": " + std::string(to_string(a.kind)) + " vs " + std::string(to_string(b.kind));
  if (a.bound != b.bound) return path + ": bound " + std::to_string(a.bound) + " vs " + std::to_string(b.bound);
  if (a.extensibility != b.extensibility || a.bit_bound != b.bit_bound) return path + ": extensibility or bit bound";
  if (a.element) return layout_difference(*a.element, *b.element, path + "[]");
  if (a.enumerators.size() != b.enumerators.size()) return path + ": enumerator count";
  for (size_t i = 0; i < a.enumerators.size(); ++i) {
    if (a.enumerators[i].name != b.enumerators[i].name || a.enumerators[i].value != b.enumerators[i].value) {
      return path + ": enumerator " + a.enumerators[i].name;
    }
  }
  if (a.members.size() != b.members.size()) return path + ": member count";
  for (size_t i = 0; i < a.members.size(); ++i) {
    const auto& ma = a.members[i];
    const auto& mb = b.members[i];
    if (ma.name != mb.name || ma.key != mb.key) return path + ": member " + ma.name + " vs " + mb.name;
    if (auto d = layout_difference(*ma.type, *mb.type, path + "." + ma.name); !d.empty()) return d;
  }
  return "";
}

TEST(SaMsgsIdl, FollowsIdl4IdentifierRules) {
  const std::string text = read_source(kIdl);
  ASSERT_FALSE(text.empty()) << "SA_SOURCE_DIR/" << kIdl << " not readable";
  try {
    sa::cdr::check_idl4_identifiers(text, kIdl);
  } catch (const sa::ConfigError& e) {
    ADD_FAILURE() << e.what() << "\n(fastddsgen and other IDL 4 compilers refuse this; see the top of " << kIdl << ")";
  }
}

TEST(SaMsgsIdl, RecordedIdlBreaksTheRulesAndStillDecodes) {
  const std::string recorded = read_source(kRecorded);
  ASSERT_FALSE(recorded.empty()) << kRecorded;
  try {
    sa::cdr::check_idl4_identifiers(recorded, kRecorded);
    ADD_FAILURE() << "the recorded IDL breaks the IDL 4 rules (Pose pose;): the check must say so";
  } catch (const sa::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("member 'pose' of struct 'foxglove::ArrowPrimitive'"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(Schema(recorded, kRecorded)) << "recordings carry this text as their schema";
}

TEST(SaMsgsIdl, WireLayoutIsThatOfTheRecordedIdl) {
  const Schema now(read_source(kIdl), kIdl);
  const Schema recorded(read_source(kRecorded), kRecorded);
  for (const auto& name : recorded.type_names()) {
    const auto renamed = kRenamed.find(name);
    const std::string current = renamed == kRenamed.end() ? name : renamed->second;
    const Type* t = now.find(current);
    ASSERT_NE(t, nullptr) << name << " is gone (topic type names must not change)";
    EXPECT_EQ(layout_difference(recorded.get(name), *t, name), "");
  }
}

}  // namespace
