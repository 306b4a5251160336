#pragma once
// Helpers shared by the logger integration tests: lockstep deployments from YAML text,
// reading a recording back per topic, the Node.js validator's npm folder, python3.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "logger_test_source.hpp"
#include "sa/catalog/catalog.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/runtime/deployment.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/support.hpp"

namespace sa::logger_test {

namespace fs = std::filesystem;

inline void register_all() {
  catalog::register_all_components();
  register_source(runtime::ComponentRegistry::instance());
}

// Configures a lockstep deployment from YAML text (one process), runs `ticks` ticks (or
// until a component stops it) and deactivates everything (the logger closes its file).
inline uint64_t run_lockstep(const std::string& yaml, uint64_t ticks) {
  register_all();
  auto spec = runtime::parse_deployment(yaml, "logger_test.yaml");
  runtime::HostOptions ho;
  ho.install_signal_handlers = false;
  runtime::ProcessHost host(spec, "", ho);
  host.configure();
  const uint64_t ran = host.run_ticks(ticks);
  host.deactivate_all();
  return ran;
}

struct Msg {
  uint32_t seq = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::vector<std::byte> data;
};

inline std::map<std::string, std::vector<Msg>> read_topics(const fs::path& file) {
  std::map<std::string, std::vector<Msg>> out;
  mcap::Reader r(file);
  r.read_messages({}, [&](const mcap::MessageView& m) {
    out[m.channel->topic].push_back({m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    return true;
  });
  return out;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

// The Debian python3 (h5py is a Debian package; the pyenv python on PATH lacks it).
inline std::string python3() { return "/usr/bin/python3"; }

// Installs the pinned packages of tests/support/mcap_node into the build tree once (as
// tests/unit/mcap/node_validate_test.cpp does, same folder and stamp). Returns "" or why not.
inline std::string prepare_node_dir(fs::path& dir_out) {
  const char* bin = std::getenv("SA_BINARY_DIR");
  const char* src = std::getenv("SA_SOURCE_DIR");
  if (bin == nullptr || src == nullptr) return "run through ctest (SA_BINARY_DIR / SA_SOURCE_DIR unset)";
  const fs::path s = fs::path(src) / "tests" / "support" / "mcap_node";
  const fs::path dir = fs::path(bin) / "npm" / "mcap_node";
  dir_out = dir;
  if (test::run_command("command -v node && command -v npm", 10).exit_code != 0) {
    return "node and npm are required for the independent MCAP reader (apt: nodejs npm)";
  }
  fs::create_directories(dir);
  const int lock = ::open((dir / ".install.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  std::string error;
  for (const char* f : {"package.json", "package-lock.json", "validate.mjs"}) {
    if (fs::exists(s / f)) fs::copy_file(s / f, dir / f, fs::copy_options::overwrite_existing);
  }
  const std::string want = slurp(s / "package.json") + slurp(s / "package-lock.json");
  if (!fs::exists(dir / "node_modules" / "@mcap" / "core") || slurp(dir / ".install.stamp") != want) {
    const auto r = test::run_command("cd " + quote(dir) + " && npm install --no-audit --no-fund --ignore-scripts " +
                                         "--omit-lockfile-registry-resolved --cache " + quote(dir / ".npm-cache"),
                                     280);
    if (r.exit_code != 0) {
      error = "npm install in " + dir.string() + " failed (exit " + std::to_string(r.exit_code) +
              "); the independent MCAP reader is required. Output:\n" + r.output;
    } else {
      std::ofstream(dir / ".install.stamp", std::ios::binary) << want;
    }
  }
  if (lock >= 0) ::close(lock);
  return error;
}

}  // namespace sa::logger_test
