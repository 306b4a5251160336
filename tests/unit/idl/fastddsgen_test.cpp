// Fast DDS's generator (Debian package fastddsgen, Java) accepts idl/sa_msgs.idl as it is:
// no -cs (case-sensitive) option, no edits. Skipped where fastddsgen is not installed
// (./sa does not install it: it brings ~80 MB of Java); sa_msgs_idl_test checks the same
// identifier rules without it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "sa/cdr/types.hpp"
#include "sa/test/support.hpp"

namespace {

TEST(Fastddsgen, AcceptsTheProjectIdlUnchanged) {
  if (sa::test::run_command("command -v fastddsgen", 10).exit_code != 0) {
    GTEST_SKIP() << "fastddsgen not installed (apt-get install fastddsgen)";
  }
  const std::string idl = sa::test::source_dir() + "/idl/sa_msgs.idl";
  const std::string out = sa::test::temp_dir("fastddsgen");
  const auto r = sa::test::run_command("fastddsgen -d '" + out + "' '" + idl + "'", 240);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("error"), std::string::npos) << r.output;
  // Fast DDS registers each type under its IDL scoped name, the name other participants match.
  const std::string types = sa::test::read_file(out + "/sa_msgsPubSubTypes.cxx");
  const sa::cdr::Schema schema(sa::test::read_file(idl), idl);
  for (const auto& name : schema.type_names()) {
    if (schema.get(name).kind != sa::cdr::Kind::structure) continue;
    EXPECT_NE(types.find("setName(\"" + name + "\")"), std::string::npos) << name;
  }
  // The escaped `_component` is the member `component`, as in Cyclone's generated C.
  EXPECT_NE(sa::test::read_file(out + "/sa_msgs.h").find("& component()"), std::string::npos);
  std::filesystem::remove_all(out);
}

}  // namespace
