// `sa robot model`: the JSON it prints is well-formed, has the documented shape, matches
// the reference ready pose, and bad --q values exit with status 2.
#include <sys/wait.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

namespace {

// A minimal JSON reader (objects, arrays, numbers, strings): enough to check the shape.
struct Json {
  std::variant<double, std::string, std::vector<Json>, std::map<std::string, Json>> v;
  const std::vector<Json>& arr() const { return std::get<std::vector<Json>>(v); }
  const std::map<std::string, Json>& obj() const { return std::get<std::map<std::string, Json>>(v); }
  double num() const { return std::get<double>(v); }
  const std::string& str() const { return std::get<std::string>(v); }
};

class Parser {
 public:
  explicit Parser(const std::string& s) : s_(s) {}
  Json parse() {
    Json j = value();
    ws();
    if (i_ != s_.size()) fail("trailing characters");
    return j;
  }

 private:
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(std::string("JSON: ") + what + " at offset " + std::to_string(i_));
  }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    ws();
    if (i_ >= s_.size() || s_[i_] != c) fail("unexpected character");
    ++i_;
  }
  std::string string() {
    expect('"');
    const size_t end = s_.find('"', i_);
    if (end == std::string::npos) fail("unterminated string");
    std::string out = s_.substr(i_, end - i_);
    i_ = end + 1;
    return out;
  }
  Json value() {
    ws();
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (c == '"') return Json{string()};
    if (c == '[') {
      ++i_;
      std::vector<Json> a;
      ws();
      if (s_[i_] == ']') return ++i_, Json{a};
      while (true) {
        a.push_back(value());
        ws();
        if (s_[i_] == ']') return ++i_, Json{a};
        expect(',');
      }
    }
    if (c == '{') {
      ++i_;
      std::map<std::string, Json> o;
      while (true) {
        const std::string k = string();
        expect(':');
        o[k] = value();
        ws();
        if (s_[i_] == '}') return ++i_, Json{o};
        expect(',');
      }
    }
    // JSON numbers only: no nan/inf, no leading '+'.
    if (!(c == '-' || std::isdigit(static_cast<unsigned char>(c)))) fail("not a JSON value");
    char* stop = nullptr;
    const double x = std::strtod(s_.c_str() + i_, &stop);
    i_ = static_cast<size_t>(stop - s_.c_str());
    return Json{x};
  }
  const std::string& s_;
  size_t i_ = 0;
};

struct SaRun {
  int status;
  std::string out;
};

SaRun run_sa(const std::string& args) {
  const char* bin = std::getenv("SA_BIN");
  if (bin == nullptr) return {-1, "SA_BIN not set"};
  const std::string cmd = std::string("'") + bin + "' " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

const char* kReady = "0,-0.7853981633974483,0,-2.356194490192345,0,1.5707963267948966,0.7853981633974483";

void expect_matrix(const Json& j, size_t rows, size_t cols) {
  ASSERT_EQ(j.arr().size(), rows);
  for (const Json& r : j.arr()) {
    ASSERT_EQ(r.arr().size(), cols);
    for (const Json& x : r.arr()) EXPECT_TRUE(std::isfinite(x.num()));
  }
}

TEST(RobotCli, ModelJsonHasTheDocumentedShapeAndReferencePose) {
  const SaRun r = run_sa(std::string("robot model --q ") + kReady + " --dq 0.1,0,0,0,0,0,0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const Json j = Parser(r.out).parse();
  const auto& o = j.obj();
  for (const char* key : {"q", "dq", "tool", "payload", "position", "quaternion", "jacobian", "M", "c", "g"}) {
    EXPECT_TRUE(o.count(key)) << key;
  }
  EXPECT_EQ(o.at("tool").str(), "flange");
  EXPECT_EQ(o.at("payload").str(), "none");
  EXPECT_EQ(o.at("q").arr().size(), 7u);
  EXPECT_NEAR(o.at("dq").arr()[0].num(), 0.1, 1e-15);
  const auto& p = o.at("position").arr();
  ASSERT_EQ(p.size(), 3u);
  // Reference: flange at about (0.307, 0, 0.590) m in the ready pose.
  EXPECT_NEAR(p[0].num(), 0.307, 1e-3);
  EXPECT_NEAR(p[1].num(), 0.0, 1e-9);
  EXPECT_NEAR(p[2].num(), 0.590, 1e-3);
  const auto& quat = o.at("quaternion").arr();
  ASSERT_EQ(quat.size(), 4u);
  double n2 = 0.0;
  for (const Json& x : quat) n2 += x.num() * x.num();
  EXPECT_NEAR(n2, 1.0, 1e-12);
  // Flange pointing down: a rotation by pi about a horizontal axis, so w (last) ~ 0.
  EXPECT_NEAR(quat[3].num(), 0.0, 1e-9);
  expect_matrix(o.at("jacobian"), 6, 7);
  expect_matrix(o.at("M"), 7, 7);
  // Joint 1's angular row entry (wz) is 1: its axis is the base z.
  EXPECT_NEAR(o.at("jacobian").arr()[5].arr()[0].num(), 1.0, 1e-12);
  EXPECT_EQ(o.at("c").arr().size(), 7u);
  EXPECT_EQ(o.at("g").arr().size(), 7u);
  // Joint 1 is about the gravity axis.
  EXPECT_NEAR(o.at("g").arr()[0].num(), 0.0, 1e-9);
}

TEST(RobotCli, PegToolMovesTheEeDownTheFlangeAxis) {
  const SaRun flange = run_sa(std::string("robot model --q ") + kReady + " --json");
  const SaRun peg = run_sa(std::string("robot model --q ") + kReady + " --tool peg --payload task --json");
  ASSERT_EQ(flange.status, 0);
  ASSERT_EQ(peg.status, 0);
  const Json a = Parser(flange.out).parse();
  const Json b = Parser(peg.out).parse();
  // The flange points down in the ready pose: the tip is 0.1034 + 0.05 m lower.
  EXPECT_NEAR(a.obj().at("position").arr()[2].num() - b.obj().at("position").arr()[2].num(), 0.1534, 1e-9);
  EXPECT_EQ(b.obj().at("payload").str(), "task");
  // The payload (about 0.82 kg) makes holding the arm harder at joint 4.
  EXPECT_GT(std::abs(b.obj().at("g").arr()[3].num()), std::abs(a.obj().at("g").arr()[3].num()) + 1.0);
}

TEST(RobotCli, TableOutputWithoutJson) {
  const SaRun r = run_sa(std::string("robot model --q ") + kReady);
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("J_O"), std::string::npos);
  EXPECT_NE(r.out.find("0.30689"), std::string::npos);
}

TEST(RobotCli, BadJointVectorsExitWithStatus2) {
  for (const char* q : {"1,2,3", "1,2,3,4,5,6,7,8", "1,2,3,4,5,6,x", "1,2,3,4,5,6,nan", "1,2,3,4,5,6,inf",
                        "1,2,,3,4,5,6", "\"\""}) {
    EXPECT_EQ(run_sa(std::string("robot model --json --q ") + q).status, 2) << q;
  }
  EXPECT_EQ(run_sa("robot model --json").status, 2);
  EXPECT_EQ(run_sa(std::string("robot model --q ") + kReady + " --tool hammer").status, 2);
  EXPECT_EQ(run_sa(std::string("robot model --q ") + kReady + " --payload lots").status, 2);
  EXPECT_EQ(run_sa(std::string("robot model --q ") + kReady + " --dq 1,2").status, 2);
}

}  // namespace
