// Integration: files from sa::mcap::Writer (all compressions, and a recovered
// truncated file) are read by an independent implementation, Foxglove's
// @mcap/core (tests/support/mcap_node/validate.mjs), which must agree on the
// counts, schemas, time range, metadata and the decoded CDR values.
// The npm packages are installed once into ${SA_BINARY_DIR}/npm/mcap_node; if
// that fails the test FAILS (the independent check is not optional).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mcap_test_support.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/recover.hpp"
#include "sa/mcap/writer.hpp"

namespace sa::mcap {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

struct RunResult {
  int exit_code = -1;
  std::string output;
};

RunResult run(const std::string& command) {
  RunResult r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string find_tool(const char* name) {
  const RunResult r = run(std::string("command -v ") + name);
  if (r.exit_code != 0) return {};
  std::string s = r.output;
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Installs the pinned packages into the build tree once; reruns skip npm when the
// stamp matches package.json + package-lock.json. Returns "" or the failure text.
std::string prepare_node_dir(const fs::path& src, const fs::path& dir) {
  fs::create_directories(dir);
  for (const char* f : {"package.json", "package-lock.json", "validate.mjs"}) {
    if (fs::exists(src / f)) fs::copy_file(src / f, dir / f, fs::copy_options::overwrite_existing);
  }
  const std::string want_stamp = slurp(src / "package.json") + slurp(src / "package-lock.json");
  // Serialise concurrent test processes on the same build tree.
  const int lock = ::open((dir / ".install.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  std::string error;
  if (!fs::exists(dir / "node_modules" / "@mcap" / "core") || slurp(dir / ".install.stamp") != want_stamp) {
    const RunResult r = run("cd " + quote(dir) + " && npm install --no-audit --no-fund --ignore-scripts " +
                            "--omit-lockfile-registry-resolved --cache " + quote(dir / ".npm-cache"));
    if (r.exit_code != 0) {
      error = "npm install in " + dir.string() + " failed (exit " + std::to_string(r.exit_code) +
              "); the independent MCAP reader is required. Output:\n" + r.output;
    } else {
      std::ofstream(dir / ".install.stamp", std::ios::binary) << want_stamp;
    }
  }
  if (lock >= 0) ::close(lock);
  return error;
}

// A CDR (XCDR1 little-endian) encoding of
//   struct Sample { double x; uint32 n; string label; };
std::vector<std::byte> sample_cdr(double x, std::uint32_t n, const std::string& label) {
  std::vector<std::byte> b = {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}};  // CDR_LE header
  auto put = [&b](const void* p, std::size_t size) {
    const auto* c = static_cast<const std::byte*>(p);
    b.insert(b.end(), c, c + size);
  };
  put(&x, 8);  // offset 0 after the header: 8-aligned
  put(&n, 4);  // offset 8
  const std::uint32_t len = static_cast<std::uint32_t>(label.size() + 1);
  put(&len, 4);  // offset 12
  put(label.data(), label.size());
  b.push_back(std::byte{0});
  return b;
}

constexpr const char* kSampleIdl =
    "module sa {\n  module msg {\n    struct Sample {\n      double x;\n      uint32 n;\n      string label;\n    };\n "
    " };\n};\n";

struct Expect {
  std::size_t samples = 0;
  std::size_t raws = 0;
  Timestamp first = 0, last = 0;
};

Expect write_file(const fs::path& path, Compression c, bool background) {
  WriterOptions o;
  o.profile = "sa";
  o.chunk_size = 8192;
  o.compression = c;
  o.background_compression = background;
  Writer w;
  w.open(path, o);
  const auto s = w.add_schema("sa::msg::Sample", "omgidl", std::string_view(kSampleIdl));
  const auto sample = w.add_channel(s, "/sample", "cdr", {{"rate_hz", "1000"}});
  const auto raw = w.add_channel(0, "/raw", "raw");
  std::mt19937_64 rng(5);
  Expect e;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const Timestamp t = 1'700'000'000'000'000'000ull + i * 1'000'000ull;
    const auto m = sample_cdr(0.25 * i, i, "L" + std::to_string(i % 10));
    EXPECT_TRUE(w.write_message(sample, i, t, t, m));
    ++e.samples;
    if (i % 3 == 0) {
      // Out of order by up to 2 ms: the index must still give log-time order.
      const Timestamp tr = t - rng() % 2'000'000ull;
      EXPECT_TRUE(w.write_message(raw, i, tr, tr, test::random_payload(rng, rng() % 3000)));
      ++e.raws;
      e.first = e.first == 0 ? tr : std::min(e.first, tr);
    }
    e.first = e.first == 0 ? t : std::min(e.first, t);
    e.last = std::max(e.last, t);
    if (i == 1500) {
      Attachment a{t, t, "calibration.yaml", "application/yaml", test::random_payload(rng, 500)};
      w.add_attachment(a);
    }
  }
  w.add_metadata("run", {{"task", "peg_in_hole"}, {"clearance_mm", "0.05"}});
  w.close();
  return e;
}

std::string expectation_json(std::size_t samples, std::size_t raws, Timestamp first, Timestamp last,
                             const std::string& compression, bool with_extras) {
  std::ostringstream j;
  j << "{\n  \"profile\": \"sa\",\n  \"messageCount\": " << samples + raws << ",\n  \"compression\": [\"" << compression
    << "\"],\n  \"topics\": {\"/sample\": " << samples << ", \"/raw\": " << raws << "},\n"
    << "  \"schemas\": [{\"id\": 1, \"name\": \"sa::msg::Sample\", \"encoding\": \"omgidl\"}],\n"
    << "  \"firstLogTime\": \"" << first << "\",\n  \"lastLogTime\": \"" << last << "\",\n";
  if (with_extras) {
    j << "  \"attachmentCount\": 1,\n  \"metadata\": {\"run\": {\"task\": \"peg_in_hole\", \"clearance_mm\": "
         "\"0.05\"}},\n";
  }
  j << "  \"decoded\": {\"/sample\": [{\"x\": 0, \"n\": 0, \"label\": \"L0\"}, {\"x\": 0.25, \"n\": 1, \"label\": "
       "\"L1\"}]}\n}\n";
  return j.str();
}

class NodeValidator : public testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("SA_BINARY_DIR");
    const char* src = std::getenv("SA_SOURCE_DIR");
    ASSERT_TRUE(bin != nullptr && src != nullptr) << "run through ctest (SA_BINARY_DIR / SA_SOURCE_DIR unset)";
    node_ = find_tool("node");
    ASSERT_FALSE(node_.empty()) << "node not found in PATH; it is required for the independent MCAP reader";
    ASSERT_FALSE(find_tool("npm").empty()) << "npm not found in PATH";
    dir_ = fs::path(bin) / "npm" / "mcap_node";
    const std::string error = prepare_node_dir(fs::path(src) / "tests" / "support" / "mcap_node", dir_);
    ASSERT_TRUE(error.empty()) << error;
  }

  RunResult validate(const fs::path& file, const fs::path& expect) const {
    return run(quote(node_) + " " + quote(dir_ / "validate.mjs") + " " + quote(file) + " --expect-json " +
               quote(expect) + " --decode 2");
  }

  std::string node_;
  fs::path dir_;
};

TEST_F(NodeValidator, FoxgloveReaderAgreesOnEveryCompression) {
  TempDir tmp;
  struct Case {
    Compression c;
    bool background;
  };
  for (const Case k : {Case{Compression::zstd, false}, Case{Compression::lz4, true}, Case{Compression::none, false}}) {
    const std::string name = k.c == Compression::none ? "none" : std::string(compression_name(k.c));
    SCOPED_TRACE(name);
    const auto file = tmp / (name + ".mcap");
    const Expect e = write_file(file, k.c, k.background);
    const auto expect = tmp / (name + ".expect.json");
    std::ofstream(expect) << expectation_json(e.samples, e.raws, e.first, e.last, std::string(compression_name(k.c)),
                                              true);
    const RunResult r = validate(file, expect);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("\"problems\": []"), std::string::npos) << r.output;
  }
}

TEST_F(NodeValidator, FoxgloveReaderAcceptsARecoveredFile) {
  TempDir tmp;
  const auto file = tmp / "full.mcap";
  write_file(file, Compression::zstd, false);
  // Cut in the middle of the 10th chunk, as a SIGKILL would leave it.
  Reader full(file);
  ASSERT_GT(full.chunk_indexes().size(), 12u);
  const auto& ci = full.chunk_indexes()[9];
  const auto cut = tmp / "cut.mcap";
  fs::copy_file(file, cut);
  fs::resize_file(cut, ci.chunk_start_offset + ci.chunk_length / 2);
  // What survives: the messages of chunks 0..8, counted through the intact file.
  std::size_t samples = 0, raws = 0;
  Timestamp first = ~Timestamp{0}, last = 0;
  full.read_messages({}, [&](const MessageView& v) {
    if (v.chunk_offset < ci.chunk_start_offset) {
      (v.channel->topic == "/sample" ? samples : raws)++;
      first = std::min(first, v.log_time);
      last = std::max(last, v.log_time);
    }
    return true;
  });
  const auto fixed = tmp / "fixed.mcap";
  const RecoverReport rep = recover(cut, fixed, RecoverOptions{Compression::lz4, 1 << 16});
  ASSERT_EQ(rep.messages, samples + raws) << rep.stop_reason;
  const auto expect = tmp / "fixed.expect.json";
  std::ofstream(expect) << expectation_json(samples, raws, first, last, "lz4", false);
  const RunResult r = validate(fixed, expect);
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(NodeValidator, ValidatorRejectsADamagedFile) {
  // The independent check must be able to fail: a flipped byte in a chunk.
  TempDir tmp;
  const auto file = tmp / "bad.mcap";
  write_file(file, Compression::none, false);
  std::uint64_t at = 0;
  {
    Reader r(file);
    at = r.chunk_indexes()[3].chunk_start_offset + r.chunk_indexes()[3].chunk_length - 5;
  }
  auto b = test::read_bytes(file);
  b[at] ^= std::byte{0x20};
  test::write_bytes(file, b);
  const auto expect = tmp / "none.json";
  std::ofstream(expect) << "{}";
  const RunResult r = validate(file, expect);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("Incorrect chunk CRC"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sa::mcap
