#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>

#include <spdlog/spdlog.h>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"

namespace sa::launcher {
namespace {

constexpr double kStartupGraceS = 10.0;  // a process must report status this soon after starting

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw RuntimeError("cannot resolve /proc/self/exe");
  buf[n] = '\0';
  return buf;
}

void sleep_ms(int ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1'000'000L};
  nanosleep(&ts, nullptr);
}

}  // namespace

void Supervisor::select_processes(const std::string& host) {
  for (const auto* p : spec_.processes_on(host)) {
    Child c;
    c.spec = p;
    if (!o_.log_dir.empty()) c.log = std::make_unique<std::ofstream>(o_.log_dir + "/" + p->name + ".log");
    children_.push_back(std::move(c));
  }
  if (children_.empty()) throw ConfigError(spec_.file + ": no processes for host '" + host + "'");
}

Child* Supervisor::find_child(const std::string& name) {
  for (auto& c : children_) {
    if (c.spec->name == name) return &c;
  }
  return nullptr;
}

void Supervisor::start(StatusCollector& status) {
  exe_ = self_exe();
  std::set<std::string> started;
  while (started.size() < children_.size() && !stop_.requested()) {
    bool progressed = false;
    for (auto& c : children_) {
      if (started.count(c.spec->name)) continue;
      bool ready = true;
      for (const auto& dep : c.spec->depends_on) {
        // Dependencies on another host are that host's business.
        if (find_child(dep) && !started.count(dep)) ready = false;
      }
      if (!ready) continue;
      for (const auto& dep : c.spec->depends_on) {
        if (find_child(dep)) wait_active(*find_child(dep), status);
      }
      spawn(c);
      started.insert(c.spec->name);
      progressed = true;
    }
    if (!progressed) throw ConfigError(spec_.file + ": depends_on has a cycle");
  }
}

// Waits (up to 10 s) until every component of `c` reports ACTIVE.
void Supervisor::wait_active(Child& c, StatusCollector& status) {
  const int64_t deadline = monotonic_now_ns() + 10 * kNsPerSec;
  while (!stop_.requested() && monotonic_now_ns() < deadline) {
    pump_output(20);
    status.poll();
    auto snap = status.snapshot();
    bool all = true;
    for (const auto& comp : c.spec->components) {
      auto it = snap.find(comp.name);
      if (it == snap.end() || it->second.state != "ACTIVE" || it->second.pid != c.pid) all = false;
    }
    if (all) return;
    reap(false);
    if (!c.running) return;
  }
  spdlog::warn("process '{}' did not report ACTIVE within 10 s; starting its dependents anyway", c.spec->name);
}

std::vector<std::string> Supervisor::child_args(const Child& c) const {
  std::vector<std::string> args = {exe_, "run-process", spec_.file, "--process", c.spec->name};
  if (!spec_.security.empty()) {
    args.push_back("--security");
    args.push_back(spec_.security);
  }
  for (const auto& [k, v] : o_.vars) {
    args.push_back("--set");
    args.push_back(k + "=" + v);
  }
  return args;
}

void Supervisor::spawn(Child& c) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw RuntimeError(std::string("pipe: ") + std::strerror(errno));
  std::vector<std::string> args = child_args(c);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw RuntimeError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Child: die with the launcher, own output to the pipe.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    for (const auto& e : o_.child_env) putenv(const_cast<char*>(e.c_str()));
    setenv("SA_RUN_TOKEN", token_.c_str(), 1);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe_.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  c.pid = pid;
  c.fd = fds[0];
  c.running = true;
  c.started_ns = monotonic_now_ns();
  c.unhealthy.clear();
  if (std::find(start_order_.begin(), start_order_.end(), &c) == start_order_.end()) start_order_.push_back(&c);
  spdlog::info("started process '{}' (pid {})", c.spec->name, pid);
}

void Supervisor::emit_line(Child& c, const std::string& line) {
  const bool pass = !o_.passthrough_marker.empty() && line.find(o_.passthrough_marker) != std::string::npos;
  if (pass) {
    std::fprintf(stdout, "%s\n", line.c_str());
    std::fflush(stdout);
  } else if (!o_.quiet_children) {
    std::fprintf(stderr, "[%s] %s\n", c.spec->name.c_str(), line.c_str());
  }
  if (c.log) *c.log << line << '\n';
}

void Supervisor::pump_output(int timeout_ms) {
  std::vector<pollfd> pfds;
  std::vector<Child*> owners;
  for (auto& c : children_) {
    if (c.fd >= 0) {
      pfds.push_back(pollfd{c.fd, POLLIN, 0});
      owners.push_back(&c);
    }
  }
  if (pfds.empty()) {
    sleep_ms(timeout_ms);
    return;
  }
  if (poll(pfds.data(), pfds.size(), timeout_ms) <= 0) return;
  for (size_t i = 0; i < pfds.size(); ++i) {
    if (pfds[i].revents & (POLLIN | POLLHUP)) read_output(*owners[i]);
  }
}

// Reads what `c` wrote until the pipe is empty, emitting complete lines; closes it at EOF.
void Supervisor::read_output(Child& c) {
  char buf[4096];
  for (;;) {
    const ssize_t n = read(c.fd, buf, sizeof(buf));
    if (n > 0) {
      c.partial.append(buf, static_cast<size_t>(n));
      size_t pos;
      while ((pos = c.partial.find('\n')) != std::string::npos) {
        emit_line(c, c.partial.substr(0, pos));
        c.partial.erase(0, pos + 1);
      }
      continue;
    }
    if (n == 0) {  // EOF: the child closed its output
      if (!c.partial.empty()) emit_line(c, c.partial);
      c.partial.clear();
      close(c.fd);
      c.fd = -1;
    }
    break;
  }
}

void Supervisor::supervise(StatusCollector& status) {
  reap(false);
  restart_due();
  supervise_heartbeats(status);
}

void Supervisor::reap(bool stopping) {
  for (auto& c : children_) {
    if (!c.running) continue;
    int st = 0;
    const pid_t r = waitpid(c.pid, &st, WNOHANG);
    if (r != c.pid) continue;
    c.running = false;
    c.last_status = st;
    pump_output(0);
    if (!stopping) on_exit(c, st);
  }
}

// Logs how `c` ended and schedules its restart per policy, or gives it up.
void Supervisor::on_exit(Child& c, int st) {
  const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
  std::string how = WIFEXITED(st) ? "exited with code " + std::to_string(WEXITSTATUS(st))
                                  : std::string("killed by signal ") + strsignal(WTERMSIG(st));
  if (!c.unhealthy.empty()) how += " (unresponsive: " + c.unhealthy + ")";
  const bool config_error = WIFEXITED(st) && WEXITSTATUS(st) == 2;
  const bool restart = !config_error && (c.spec->restart == runtime::RestartPolicy::always ||
                                         (c.spec->restart == runtime::RestartPolicy::on_failure && !ok));
  if (restart && c.restarts < c.spec->max_restarts) {
    const double backoff = c.spec->restart_backoff_s * (1 << std::min(c.restarts, 6));
    spdlog::warn("process '{}' {}; restarting in {:.1f} s ({}/{})", c.spec->name, how, backoff, c.restarts + 1,
                 c.spec->max_restarts);
    c.restart_at_ns = monotonic_now_ns() + s_to_ns(backoff);
    return;
  }
  if (ok) {
    spdlog::info("process '{}' {}", c.spec->name, how);
  } else {
    spdlog::error("process '{}' {}{}", c.spec->name, how,
                  restart ? " (restart limit reached)" : config_error ? " (configuration error)" : "");
  }
  c.gave_up = !ok;
  c.restart_at_ns = 0;
}

void Supervisor::restart_due() {
  const int64_t now = monotonic_now_ns();
  for (auto& c : children_) {
    if (!c.running && c.restart_at_ns != 0 && now >= c.restart_at_ns) {
      c.restart_at_ns = 0;
      ++c.restarts;
      if (c.fd >= 0) {
        close(c.fd);
        c.fd = -1;
      }
      spawn(c);
    }
  }
}

// Kills a running process whose components stopped publishing sa/status (the process
// hangs, or its DDS side died); reap() then restarts it per policy.
void Supervisor::supervise_heartbeats(StatusCollector& status) {
  const int64_t now = monotonic_now_ns();
  std::map<std::string, ComponentHealth> snap;
  bool have_snap = false;
  for (auto& c : children_) {
    if (!c.running || !c.unhealthy.empty() || c.spec->heartbeat_timeout_s <= 0) continue;
    if (!have_snap) {
      snap = status.snapshot();
      have_snap = true;
    }
    int64_t latest = 0;
    for (const auto& comp : c.spec->components) {
      auto it = snap.find(comp.name);
      if (it != snap.end() && it->second.pid == c.pid) latest = std::max(latest, it->second.received_mono_ns);
    }
    const double timeout = c.spec->heartbeat_timeout_s;
    std::string why;
    if (latest == 0 && ns_to_s(now - c.started_ns) > std::max(kStartupGraceS, timeout)) {
      why = "published no status within " + std::to_string(static_cast<int>(std::max(kStartupGraceS, timeout))) +
            " s of starting";
    } else if (latest != 0 && ns_to_s(now - latest) > timeout) {
      char b[96];
      std::snprintf(b, sizeof(b), "published no status heartbeat for %.1f s (limit %.1f s)", ns_to_s(now - latest),
                    timeout);
      why = b;
    }
    if (why.empty()) continue;
    spdlog::error("process '{}' (pid {}) {}: killing it", c.spec->name, c.pid, why);
    c.unhealthy = why;
    kill(c.pid, SIGKILL);
  }
}

bool Supervisor::all_gave_up() const {
  for (const auto& c : children_) {
    if (c.running || c.restart_at_ns != 0) return false;
  }
  return true;
}

void Supervisor::stop_children() {
  // Reverse start order: dependents stop before what they depend on.
  std::set<Child*> signalled;
  for (auto it = start_order_.rbegin(); it != start_order_.rend(); ++it) {
    if ((*it)->running && signalled.insert(*it).second) kill((*it)->pid, SIGTERM);
  }
  for (auto& c : children_) {
    if (c.running && !signalled.count(&c)) kill(c.pid, SIGTERM);
  }
  const int64_t deadline = monotonic_now_ns() + 1500 * kNsPerMs;
  while (monotonic_now_ns() < deadline) {
    pump_output(10);
    reap(true);
    bool any = false;
    for (const auto& c : children_) any = any || c.running;
    if (!any) break;
  }
  for (auto& c : children_) {
    if (c.running) {
      spdlog::warn("process '{}' did not stop within 1.5 s; killing it", c.spec->name);
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &c.last_status, 0);
      c.running = false;
    }
  }
  pump_output(0);
}

bool Supervisor::any_failed() const {
  bool failed = false;
  for (const auto& c : children_) {
    failed = failed || c.gave_up || !(WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0);
  }
  return failed;
}

}  // namespace sa::launcher
