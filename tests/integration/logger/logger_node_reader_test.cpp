// Independent readers: Foxglove's @mcap/core validates a recording made by the logger
// component (summary, statistics, chunk and message indexes, every CRC, a second pass as
// a stream) and @foxglove/omgidl-serialization decodes every message of every type with the
// IDL text embedded in the file; the decoded field values must equal what the source
// published (closed-form functions of the tick, computed here independently of the file).
#include <cstdio>

#include "logger_test_util.hpp"
#include "sa/mcap/reader.hpp"

namespace sa::logger_test {
namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

template <size_t N>
std::string arr(const std::array<double, N>& v, size_t from, size_t n) {
  std::string s = "[";
  for (size_t i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[from + i]);
  return s + "]";
}

std::string header(const std::string& source, uint64_t seq, int64_t stamp) {
  return "\"header\": {\"source\": \"" + source + "\", \"seq\": \"" + std::to_string(seq) + "\", \"stamp_ns\": \"" +
         std::to_string(stamp) + "\"}";
}

// The decoded values the source published for `ticks` ticks (all streams every tick).
std::string expected_decoded(int64_t ticks, size_t image_bytes) {
  std::string js, lj, pose, wr, fff, eta, contact, img, info;
  const std::string src = "logger_test_source";
  for (int64_t k = 0; k < ticks; ++k) {
    const std::string sep = k ? ",\n" : "";
    const int64_t t = k * 1'000'000;
    const uint64_t seq = static_cast<uint64_t>(k + 1);
    const auto f = expected_follower(k);
    js += sep + "{" + header(src, seq, t) + ", \"q\": " + arr(f, 0, 7) + ", \"dq\": " + arr(f, 7, 7) +
          ", \"tau_ext\": " + arr(f, 14, 7) + ", \"tdpa_E_in\": [0, 0, 0, 0, 0, 0, 0]}";
    const auto l = expected_leader(k);
    lj += sep + "{" + header(src, seq, t) + ", \"q\": " + arr(l, 0, 7) + ", \"dq\": " + arr(l, 7, 7) + "}";
    const auto p = expected_pose(k);
    pose += sep + "{" + header(src, seq, t) + ", \"position\": " + arr(p, 0, 3) + ", \"quaternion\": " + arr(p, 3, 4) +
            ", \"velocity\": " + arr(p, 7, 6) + "}";
    const auto w = expected_wrench(k);
    wr += sep + "{" + header(src, seq, t) + ", \"force\": " + arr(w, 0, 3) + ", \"torque\": " + arr(w, 3, 3) + "}";
    const auto ff = expected_fff(k);
    fff += sep + "{" + header(src, seq, t) + ", \"force\": " + arr(ff, 0, 3) + ", \"torque\": " + arr(ff, 3, 3) + "}";
    eta += sep + "{" + header(src, seq, t) + ", \"eta\": " + num(expected_eta(k)) + ", \"skill\": \"" +
           expected_skill(k) + "\", \"reason\": \"test\"}";
    const auto c = expected_contact(k);
    contact += sep + "{" + header(src, seq, t) + ", \"phase\": " + std::to_string(expected_phase(k)) +
               ", \"lateral_force\": " + num(c[0]) + ", \"axial_force\": " + num(c[1]) + ", \"depth\": " + num(c[2]) +
               ", \"near_hole\": false, \"first_contact\": false}";
  }
  // Camera frames at 0, 1/30 s, ... (the source's frame clock), stamp = the tick's time.
  int64_t next = 0;
  uint64_t frame = 0;
  for (int64_t k = 0; k < ticks; ++k) {
    const int64_t t = k * 1'000'000;
    if (t < next) continue;
    next += static_cast<int64_t>(1e9 / 30.0);
    ++frame;
    std::string px = "[";
    for (size_t i = 0; i < image_bytes; ++i) px += (i ? ", " : "") + std::to_string(expected_pixel(k, i));
    px += "]";
    img += std::string(frame > 1 ? ",\n" : "") + "{\"timestamp\": {\"sec\": 0, \"nsec\": " + std::to_string(t) +
           "}, \"frame_id\": \"left\", \"data\": " + px + ", \"format\": \"jpeg\"}";
    info += std::string(frame > 1 ? ",\n" : "") + "{" + header(src, frame, t) +
            ", \"camera\": \"left\", \"width\": 640, \"height\": 480, \"format\": \"jpeg\", \"encoded_bytes\": " +
            std::to_string(image_bytes) + "}";
  }
  return "{\n\"sa/follower/joint_state\": [" + js + "],\n\"sa/leader/joint_state\": [" + lj +
         "],\n\"sa/follower/ee_pose\": [" + pose + "],\n\"sa/follower/ee_wrench\": [" + wr +
         "],\n\"sa/skill/wrench\": [" + fff + "],\n\"sa/shared/autonomy\": [" + eta +
         "],\n\"sa/shared/contact_state\": [" + contact + "],\n\"sa/camera/left/image\": [" + img +
         "],\n\"sa/camera/left/frame_info\": [" + info + "]\n}";
}

class NodeReaders : public testing::Test {
 protected:
  void SetUp() override {
    const std::string err = prepare_node_dir(node_dir_);
    ASSERT_TRUE(err.empty()) << err;
  }
  test::CommandResult validate(const fs::path& file, const fs::path& expect, int decode) const {
    return test::run_command("node " + quote(node_dir_ / "validate.mjs") + " " + quote(file) + " --expect-json " +
                                 quote(expect) + " --decode " + std::to_string(decode),
                             240, false);
  }
  fs::path node_dir_;
};

TEST_F(NodeReaders, FoxgloveReadsAndDecodesEveryTypeAsPublished) {
  const fs::path dir = test::temp_dir("logger-node");
  const fs::path file = dir / "rec.mcap";
  const int64_t ticks = 700;
  const size_t image_bytes = 24;
  run_lockstep("name: node\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                   "\nprocesses:\n  - name: all\n    components:\n"
                   "      - type: logger_test_source\n        rate_hz: 1000\n"
                   "        params: {cameras: [left], image_bytes: " + std::to_string(image_bytes) + "}\n"
                   "      - type: logger\n        params: {out: \"" + file.string() + "\", compression: zstd, "
                   "chunk_kb: 64}\n",
               static_cast<uint64_t>(ticks));
  // Schema names and encodings, per-topic counts and what every message decodes to.
  const fs::path expect = dir / "expect.json";
  {
    std::ofstream e(expect);
    e << "{\"compression\": [\"zstd\"],\n"
         "\"topics\": {\"sa/follower/joint_state\": 700, \"sa/leader/joint_state\": 700, \"sa/follower/ee_pose\": 700,"
         " \"sa/follower/ee_wrench\": 700, \"sa/skill/wrench\": 700, \"sa/shared/autonomy\": 700,"
         " \"sa/shared/contact_state\": 700, \"sa/camera/left/image\": 21, \"sa/camera/left/frame_info\": 21},\n"
         "\"decoded\": "
      << expected_decoded(ticks, image_bytes) << "\n}\n";
  }
  const auto r = validate(file, expect, 100000);
  EXPECT_EQ(r.exit_code, 0) << r.output.substr(r.output.find("\"problems\""), 4000);
  EXPECT_NE(r.output.find("\"problems\": []"), std::string::npos) << r.output.substr(0, 2000);
  // Every schema the file declares is omgidl with the scoped IDL name of its topic's type.
  mcap::Reader rd(file);
  for (const auto& [id, s] : rd.schemas()) {
    EXPECT_EQ(s.encoding, "omgidl");
    EXPECT_NE(r.output.find("\"name\": \"" + s.name + "\""), std::string::npos) << s.name;
  }
  EXPECT_GT(rd.chunk_indexes().size(), 3u) << "a file with several chunks exercises the indexes";
  fs::remove_all(dir);
}

TEST_F(NodeReaders, TheCheckFailsOnAWrongFile) {
  // The same check must be able to fail: values that differ from what was published, and a
  // damaged chunk.
  const fs::path dir = test::temp_dir("logger-node-bad");
  const fs::path file = dir / "rec.mcap";
  run_lockstep("name: node\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
                   "\nprocesses:\n  - name: all\n    components:\n"
                   "      - type: logger_test_source\n        rate_hz: 1000\n"
                   "      - type: logger\n        params: {out: \"" + file.string() + "\", compression: none}\n",
               300);
  const fs::path wrong = dir / "wrong.json";
  std::ofstream(wrong) << "{\"decoded\": {\"sa/follower/ee_wrench\": [{\"force\": [0.5, 2, 3]}]}}";
  const auto r1 = validate(file, wrong, 1);
  EXPECT_EQ(r1.exit_code, 1) << r1.output;
  EXPECT_NE(r1.output.find("expectation: decoded.sa/follower/ee_wrench[0].force[0]"), std::string::npos) << r1.output;
  mcap::Reader rd(file);
  ASSERT_GT(rd.chunk_indexes().size(), 0u);
  const auto& ci = rd.chunk_indexes()[0];
  const uint64_t at = ci.chunk_start_offset + ci.chunk_length - 100;
  std::string bytes = slurp(file);
  bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
  std::ofstream(dir / "bad.mcap", std::ios::binary) << bytes;
  const fs::path none = dir / "none.json";
  std::ofstream(none) << "{}";
  const auto r2 = validate(dir / "bad.mcap", none, 0);
  EXPECT_EQ(r2.exit_code, 1) << r2.output;
  EXPECT_NE(r2.output.find("CRC"), std::string::npos) << r2.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sa::logger_test
