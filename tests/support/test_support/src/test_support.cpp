#include "sa/test/support.hpp"

#include <cerrno>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace sa::test {

dds::QosOptions observer_qos() {
  dds::QosOptions o;
  o.history_depth = 4096;
  o.disable_deadline = true;
  return o;
}

// pid % 120 alone let two tests running side by side (ctest -j2) share a domain now and then
// (an inspector test once measured a follower's wrenches): each process claims its domain with
// an exclusive lock that lives as long as the process, starting from its pid's slot.
uint32_t unique_domain() {
  static const uint32_t domain = [] {
    const uint32_t start = static_cast<uint32_t>(getpid()) % 120;
    for (uint32_t i = 0; i < 120; ++i) {
      const uint32_t d = 100 + (start + i) % 120;
      const std::string lock = "/tmp/sa-test-domain-" + std::to_string(d) + ".lock";
      const int fd = open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open: the claim ends with the process
      close(fd);
    }
    return 100 + start;
  }();
  return domain;
}

bool wait_for(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pred();
}

std::string sa_bin() {
  const char* b = std::getenv("SA_BIN");
  return b ? b : "sa";
}

std::string source_dir() {
  const char* s = std::getenv("SA_SOURCE_DIR");
  return s ? s : ".";
}

std::string temp_dir(const std::string& tag) {
  std::string tmpl = "/tmp/sa-" + tag + "-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const char* d = mkdtemp(buf.data());
  return d ? d : "/tmp";
}

CommandResult run_command(const std::string& command, double timeout_s, bool merge_stderr) {
  CommandResult r;
  const std::string out = temp_dir("cmd") + "/out";
  Background bg(command + (merge_stderr ? " 2>&1" : ""), out);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (bg.running() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.exit_code = bg.stop(SIGKILL, 5.0);
  r.output = read_file(out);
  return r;
}

Background::Background(const std::string& command, const std::string& output_file) {
  pid_ = fork();
  if (pid_ == 0) {
    setpgid(0, 0);  // own group: stop() signals the whole pipeline
    if (!output_file.empty()) {
      FILE* f = std::freopen(output_file.c_str(), "w", stdout);
      (void)f;
    }
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
}

Background::~Background() {
  if (pid_ > 0 && !reaped_) stop(SIGKILL, 5.0);
}

bool Background::running() {
  if (reaped_ || pid_ <= 0) return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

int Background::stop(int sig, double timeout_s) {
  if (pid_ <= 0) return -1;
  // The whole process group must be gone, not just the shell at its head: a child that is
  // still shutting down would otherwise outlive the test (and the network namespace it uses).
  auto group_alive = [&] { return kill(-pid_, 0) == 0 || errno != ESRCH; };
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  if (!reaped_ || group_alive()) {
    kill(-pid_, sig);
    while ((running() || group_alive()) && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (!reaped_ || group_alive()) {
      kill(-pid_, SIGKILL);
      if (!reaped_) waitpid(pid_, &status_, 0);
      reaped_ = true;
      return -1000;
    }
  }
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  return -WTERMSIG(status_);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace sa::test
