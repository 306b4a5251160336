#include "sa/launcher/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>

#include "sa/catalog/catalog.hpp"
#include "sa/common/logging.hpp"
#include "sa/launcher/status_table.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/runtime/process_host.hpp"

namespace sa::launcher {
namespace {

std::string self_exe() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw RuntimeError("cannot resolve /proc/self/exe");
  buf[n] = '\0';
  return buf;
}

struct Child {
  const runtime::ProcessSpec* spec = nullptr;
  pid_t pid = -1;
  int fd = -1;          // read end of the child's stdout+stderr
  std::string partial;  // incomplete output line
  int restarts = 0;
  int last_status = 0;
  bool running = false;
  bool gave_up = false;
  int64_t restart_at_ns = 0;
  std::unique_ptr<std::ofstream> log;
};

void sleep_ms(int ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1'000'000L};
  nanosleep(&ts, nullptr);
}

class Launcher {
 public:
  explicit Launcher(const LaunchOptions& o) : o_(o) {}

  int run() {
    spec_ = runtime::load_deployment(o_.file, o_.vars);
    if (spec_.executor == runtime::ExecutorKind::lockstep) return run_lockstep();
    select_processes();
    runtime::install_stop_signals(stop_);
    dds::Participant participant(dds::default_domain_config(spec_.domain));
    StatusCollector status(participant);
    // A component may end the deployment (e.g. the trial monitor when the trial is over).
    dds::Reader<sa_msg_Command> commands(participant, dds::topics::command());
    exe_ = self_exe();

    spdlog::info("launching '{}' ({} process{}, domain {}); Ctrl-C stops", spec_.name, children_.size(),
                 children_.size() == 1 ? "" : "es", spec_.domain);
    start_in_dependency_order(status);

    const int64_t t0 = monotonic_now_ns();
    int64_t next_table = t0 + s_to_ns(std::max(o_.status_interval_s, 0.5));
    while (!stop_.requested()) {
      pump_output(50);
      status.poll();
      reap(false);
      restart_due();
      const int64_t now = monotonic_now_ns();
      if (o_.duration_s && ns_to_s(now - t0) >= *o_.duration_s) stop_.request("duration reached");
      if (all_gave_up()) stop_.request("every process has exited");
      commands.take_each([this](const sa_msg_Command& c, const dds_sample_info_t&) {
        if (std::string_view(c.target) == "launcher" && std::string_view(c.verb) == "shutdown") {
          stop_.request(std::string("shutdown requested (") + c.args + ")");
        }
      });
      if (now >= next_table) {
        print_status(status);
        next_table = now + s_to_ns(std::max(o_.status_interval_s, 0.5));
      }
    }
    spdlog::info("stopping ({})", stop_.reason());
    stop_children();
    print_status(status);
    bool failed = false;
    for (auto& c : children_) {
      failed = failed || c.gave_up || !(WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0);
    }
    return failed ? 1 : 0;
  }

 private:
  int run_lockstep() {
    catalog::register_all_components();
    runtime::HostOptions ho;
    ho.duration_s = o_.duration_s;
    runtime::ProcessHost host(spec_, "", ho);
    host.configure();
    spdlog::info("running '{}' in lockstep ({} components, simulated time); Ctrl-C stops", spec_.name,
                 host.runners().size());
    const int64_t wall0 = monotonic_now_ns();
    const std::string reason = host.run();
    const double wall = ns_to_s(monotonic_now_ns() - wall0);
    const double sim = ns_to_s(host.clock().now_ns());
    spdlog::info("stopped ({}): {:.3f} s simulated in {:.3f} s wall ({:.1f}x real time)", reason, sim, wall,
                 wall > 0 ? sim / wall : 0.0);
    return 0;
  }

  void select_processes() {
    if (!spec_.hosts.empty() && o_.host.empty()) {
      std::string names;
      for (const auto& h : spec_.hosts) names += (names.empty() ? "" : ", ") + h.name;
      throw ConfigError(spec_.file + ": this deployment has hosts (" + names + "); choose one with --host NAME");
    }
    if (!o_.host.empty() && !spec_.hosts.empty() && !spec_.find_host(o_.host)) {
      throw ConfigError(spec_.file + ": no host named '" + o_.host + "'");
    }
    for (const auto& p : spec_.processes) {
      if (!o_.host.empty() && !spec_.hosts.empty() && p.host != o_.host) continue;
      Child c;
      c.spec = &p;
      if (!o_.log_dir.empty()) c.log = std::make_unique<std::ofstream>(o_.log_dir + "/" + p.name + ".log");
      children_.push_back(std::move(c));
    }
    if (children_.empty()) throw ConfigError(spec_.file + ": no processes for host '" + o_.host + "'");
  }

  Child* find_child(const std::string& name) {
    for (auto& c : children_) {
      if (c.spec->name == name) return &c;
    }
    return nullptr;
  }

  void start_in_dependency_order(StatusCollector& status) {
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
  void wait_active(Child& c, StatusCollector& status) {
    const int64_t deadline = monotonic_now_ns() + 10 * kNsPerSec;
    while (!stop_.requested() && monotonic_now_ns() < deadline) {
      pump_output(20);
      status.poll();
      auto snap = status.snapshot();
      bool all = true;
      for (const auto& comp : c.spec->components) {
        auto it = snap.find(comp.name);
        if (it == snap.end() || it->second.state != "ACTIVE") all = false;
      }
      if (all) return;
      reap(false);
      if (!c.running) return;
    }
    spdlog::warn("process '{}' did not report ACTIVE within 10 s; starting its dependents anyway", c.spec->name);
  }

  void spawn(Child& c) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw RuntimeError(std::string("pipe: ") + std::strerror(errno));
    std::vector<std::string> args = {exe_, "run-process", spec_.file, "--process", c.spec->name};
    for (const auto& [k, v] : o_.vars) {
      args.push_back("--set");
      args.push_back(k + "=" + v);
    }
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
    spdlog::info("started process '{}' (pid {})", c.spec->name, pid);
  }

  void emit_line(Child& c, const std::string& line) {
    const bool pass = !o_.passthrough_marker.empty() && line.find(o_.passthrough_marker) != std::string::npos;
    if (pass) {
      std::fprintf(stdout, "%s\n", line.c_str());
      std::fflush(stdout);
    } else if (!o_.quiet_children) {
      std::fprintf(stderr, "[%s] %s\n", c.spec->name.c_str(), line.c_str());
    }
    if (c.log) *c.log << line << '\n';
  }

  void pump_output(int timeout_ms) {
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
      if (!(pfds[i].revents & (POLLIN | POLLHUP))) continue;
      Child& c = *owners[i];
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
  }

  void reap(bool stopping) {
    for (auto& c : children_) {
      if (!c.running) continue;
      int st = 0;
      const pid_t r = waitpid(c.pid, &st, WNOHANG);
      if (r != c.pid) continue;
      c.running = false;
      c.last_status = st;
      pump_output(0);
      const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
      const std::string how = WIFEXITED(st) ? "exited with code " + std::to_string(WEXITSTATUS(st))
                                            : std::string("killed by signal ") + strsignal(WTERMSIG(st));
      if (stopping) continue;
      const bool config_error = WIFEXITED(st) && WEXITSTATUS(st) == 2;
      const bool restart = !config_error && (c.spec->restart == runtime::RestartPolicy::always ||
                                             (c.spec->restart == runtime::RestartPolicy::on_failure && !ok));
      if (restart && c.restarts < c.spec->max_restarts) {
        const double backoff = c.spec->restart_backoff_s * (1 << std::min(c.restarts, 6));
        spdlog::warn("process '{}' {}; restarting in {:.1f} s ({}/{})", c.spec->name, how, backoff, c.restarts + 1,
                     c.spec->max_restarts);
        c.restart_at_ns = monotonic_now_ns() + s_to_ns(backoff);
      } else {
        if (ok) {
          spdlog::info("process '{}' {}", c.spec->name, how);
        } else {
          spdlog::error("process '{}' {}{}", c.spec->name, how,
                        restart ? " (restart limit reached)" : config_error ? " (configuration error)" : "");
        }
        c.gave_up = !ok;
        c.restart_at_ns = 0;
        if (!ok && !restart) c.gave_up = true;
      }
    }
  }

  void restart_due() {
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

  bool all_gave_up() const {
    for (const auto& c : children_) {
      if (c.running || c.restart_at_ns != 0) return false;
    }
    return true;
  }

  void stop_children() {
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
      if (it->running) kill(it->pid, SIGTERM);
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

  void print_status(StatusCollector& status) {
    if (o_.status_interval_s <= 0 && !o_.on_status) return;
    std::map<std::string, int> restarts;
    for (const auto& c : children_) restarts[c.spec->name] = c.restarts;
    const std::string table = format_status_table(status.snapshot(), 3.0, restarts);
    if (o_.on_status) o_.on_status(table);
    if (o_.status_interval_s > 0) std::fprintf(stdout, "%s", table.c_str());
    std::fflush(stdout);
  }

  const LaunchOptions& o_;
  runtime::DeploymentSpec spec_;
  runtime::StopToken stop_;
  std::vector<Child> children_;
  std::string exe_;
};

}  // namespace

int launch(const LaunchOptions& options) {
  try {
    Launcher l(options);
    return l.run();
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}

int run_process(const std::string& file, const std::string& process, const std::map<std::string, std::string>& vars,
                std::optional<double> duration_s) {
  init_logging(process);
  catalog::register_all_components();
  try {
    runtime::DeploymentSpec spec = runtime::load_deployment(file, vars);
    runtime::HostOptions ho;
    ho.duration_s = duration_s;
    runtime::ProcessHost host(std::move(spec), process, ho);
    host.configure();
    spdlog::info("{} component(s) configured; running", host.runners().size());
    const std::string reason = host.run();
    spdlog::info("stopped ({})", reason);
    return 0;
  } catch (const ConfigError& e) {
    spdlog::critical("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

}  // namespace sa::launcher
