#include "sa/launcher/launcher.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>

#include "sa/catalog/catalog.hpp"
#include "sa/common/key_values.hpp"
#include "sa/common/logging.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/launcher/status_table.hpp"
#include "sa/preflight/peer_link.hpp"
#include "sa/preflight/preflight.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/security/security.hpp"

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
  int64_t started_ns = 0;       // monotonic, last spawn
  std::string unhealthy;        // why the launcher killed it (heartbeat), for the exit message
  std::unique_ptr<std::ofstream> log;
};

// Events worth telling the operator about as they happen (SPEC §8 cross-host safety).
bool is_safety_event(std::string_view kind) {
  return kind == "feedback_lost" || kind == "feedback_resumed" || kind == "stale_input" ||
         kind == "input_resumed" || kind == "safety_stop" || kind == "input_rejected" || kind == "arm_braked" ||
         kind == "input_bounded" || kind == "reflex_stop" || kind == "arm_reflex";
}

// 64 random bits as hex: this run's token for shutdown commands.
std::string make_token() {
  std::random_device rd;
  char b[17];
  std::snprintf(b, sizeof(b), "%08x%08x", rd(), rd());
  return b;
}

constexpr double kStartupGraceS = 10.0;  // a process must report status this soon after starting

void sleep_ms(int ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1'000'000L};
  nanosleep(&ts, nullptr);
}

class Launcher {
 public:
  explicit Launcher(const LaunchOptions& o) : o_(o) {}

  int run() {
    spec_ = runtime::load_deployment(o_.file, o_.vars);
    if (!o_.security.empty()) spec_.security = o_.security;
    if (o_.print_dds_config) return print_dds_config();
    if (spec_.executor == runtime::ExecutorKind::lockstep && !o_.check_only) return run_lockstep();
    resolve_host();
    if (!o_.check_only) select_processes();
    catalog::register_all_components();
    runtime::install_stop_signals(stop_);

    preflight::Report report;
    if (o_.preflight || o_.check_only) local_checks(report);
    // The launcher joins DDS like its processes do: this host's generated configuration.
    std::unique_ptr<dds::Participant> joined;
    try {
      dds::DomainConfig dc = host_.empty() ? dds::default_domain_config(spec_.domain)
                                           : runtime::host_domain_config(spec_, host_);
      if (!spec_.security.empty()) dc.security = dds::load_identity(spec_.security, "launcher");
      joined = std::make_unique<dds::Participant>(dc);
    } catch (const std::exception& e) {
      // E.g. the configured interface or address does not exist here (see the network item).
      report.add({"dds join", preflight::Verdict::fail, std::string("cannot join DDS domain with the generated "
                                                                    "configuration: ") + e.what()});
      if (o_.check_only) return finish_check(report);
      report_before_start(report);
      return refuse();
    }
    dds::Participant& participant = *joined;
    StatusCollector status(participant);
    // A component may end the deployment (e.g. the trial monitor when the trial is over).
    dds::Reader<sa_msg_Command> commands(participant, dds::topics::command());
    dds::Reader<sa_msg_Event> events(participant, dds::topics::event());
    if (!spec_.hosts.empty() && !host_.empty()) {
      link_ = std::make_unique<preflight::PeerLink>(participant, spec_, host_, token_, ca_fingerprint());
    }
    if (o_.preflight || o_.check_only) peer_checks(report);
    if (o_.check_only) return finish_check(report);
    if (o_.preflight && !report_before_start(report)) return refuse();
    if (stop_.requested()) return 0;
    exe_ = self_exe();

    spdlog::info("launching '{}'{} ({} process{}, domain {}); Ctrl-C stops", spec_.name,
                 host_.empty() ? "" : " on host '" + host_ + "'", children_.size(), children_.size() == 1 ? "" : "es",
                 spec_.domain);
    {
      std::vector<const runtime::ProcessSpec*> procs;
      for (const auto& c : children_) procs.push_back(c.spec);
      std::printf("layout (process, scheduling, loop threads with their components in tick order):\n%s",
                  runtime::layout_text(spec_, procs).c_str());
      std::fflush(stdout);
    }
    start_in_dependency_order(status);

    const int64_t t0 = monotonic_now_ns();
    int64_t next_table = t0 + s_to_ns(std::max(o_.status_interval_s, 0.5));
    while (!stop_.requested()) {
      pump_output(50);
      status.poll();
      reap(false);
      restart_due();
      supervise_heartbeats(status);
      watch_peers(status);
      const int64_t now = monotonic_now_ns();
      if (o_.duration_s && ns_to_s(now - t0) >= *o_.duration_s) stop_.request("duration reached");
      if (all_gave_up()) stop_.request("every process has exited");
      commands.take_each([this](const sa_msg_Command& c, const dds_sample_info_t&) { on_command(c); });
      events.take_each([](const sa_msg_Event& e, const dds_sample_info_t&) {
        if (is_safety_event(e.kind)) spdlog::warn("event {} from {}: {}", e.kind, e.header.source, e.detail);
      });
      if (now >= next_table) {
        print_status(status);
        next_table = now + s_to_ns(std::max(o_.status_interval_s, 0.5));
      }
    }
    spdlog::info("stopping ({})", stop_.reason());
    if (link_) link_->say_bye(stop_.reason());
    stop_children();
    status.poll();
    print_status(status);
    bool failed = false;
    for (auto& c : children_) {
      failed = failed || c.gave_up || !(WIFEXITED(c.last_status) && WEXITSTATUS(c.last_status) == 0);
    }
    return failed ? 1 : 0;
  }

 private:
  // A shutdown ends the run only with this run's token (or a peer launcher's, learned from its
  // hello): any other process on the domain could send one.
  void on_command(const sa_msg_Command& c) {
    if (std::string_view(c.target) != "launcher" || std::string_view(c.verb) != "shutdown") return;
    KeyValues kv = parse_key_values(c.args);
    auto tok = kv.find("token");
    const std::string token = tok == kv.end() ? "" : tok->second;
    const bool ok = !token.empty() && (token == token_ || (link_ && link_->knows_token(token)));
    if (tok != kv.end()) kv.erase(tok);
    const std::string what = format_key_values(kv);
    if (!ok) {
      ++ignored_shutdowns_;
      if (ignored_shutdowns_ == 1 || ignored_shutdowns_ % 100 == 0) {
        spdlog::warn("ignored a shutdown command from '{}' ({}) without this run's token ({} so far)", c.header.source,
                     what, ignored_shutdowns_);
      }
      return;
    }
    stop_.request("shutdown requested (" + what + ")");
  }

  int run_lockstep() {
    catalog::register_all_components();
    runtime::HostOptions ho;
    ho.duration_s = o_.duration_s;
    runtime::ProcessHost host(spec_, "", ho);
    host.configure();
    std::vector<const runtime::ProcessSpec*> procs;
    for (const auto& p : spec_.processes) procs.push_back(&p);
    std::printf("layout: %s", runtime::layout_text(spec_, procs).c_str());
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

  // Which host of the file this launcher is: --host, else the one whose address is
  // configured here, else the only one.
  void resolve_host() {
    if (spec_.hosts.empty()) {
      host_.clear();
      return;
    }
    std::string names;
    for (const auto& h : spec_.hosts) names += (names.empty() ? "" : ", ") + h.name;
    if (!o_.host.empty()) {
      if (!spec_.find_host(o_.host)) throw ConfigError(spec_.file + ": no host named '" + o_.host + "' (hosts: " + names + ")");
      host_ = o_.host;
      return;
    }
    host_ = preflight::detect_host(spec_, preflight::local_interfaces());
    if (host_.empty() && spec_.hosts.size() == 1) host_ = spec_.hosts.front().name;
    if (!host_.empty()) {
      spdlog::info("this machine is host '{}' (its address is configured here); --host NAME overrides", host_);
      return;
    }
    if (o_.check_only) return;  // host-independent checks only
    throw ConfigError(spec_.file + ": this deployment has hosts (" + names +
                      ") and this machine has none of their addresses; choose one with --host NAME");
  }

  void select_processes() {
    for (const auto* p : spec_.processes_on(host_)) {
      Child c;
      c.spec = p;
      if (!o_.log_dir.empty()) c.log = std::make_unique<std::ofstream>(o_.log_dir + "/" + p->name + ".log");
      children_.push_back(std::move(c));
    }
    if (children_.empty()) throw ConfigError(spec_.file + ": no processes for host '" + host_ + "'");
  }

  int print_dds_config() {
    if (spec_.hosts.empty()) {
      std::printf("<!-- %s has no hosts: section: single host, every process uses this (CYCLONEDDS_URI overrides) "
                  "-->\n%s\n",
                  spec_.file.c_str(), dds::loopback_domain_xml().c_str());
      return 0;
    }
    std::string host = o_.host;
    if (host.empty()) host = preflight::detect_host(spec_, preflight::local_interfaces());
    if (!host.empty()) {
      std::printf("%s", runtime::host_dds_xml(spec_, host).c_str());
      return 0;
    }
    for (const auto& h : spec_.hosts) std::printf("%s\n", runtime::host_dds_xml(spec_, h.name).c_str());
    return 0;
  }

  // ---- pre-flight ----------------------------------------------------------------

  void local_checks(preflight::Report& r) {
    r.add(preflight::check_deployment(spec_, host_));
    const auto local = preflight::local_interfaces();
    r.add(preflight::check_network(spec_, host_, local));
    r.add(preflight::check_dds_config(spec_, host_));
    r.add(preflight::check_realtime(spec_, runtime::probe_realtime_capabilities(), preflight::kernel_version()));
    r.add(preflight::check_governor(preflight::read_cpu_governors()));
    r.add(preflight::check_security(spec_, host_));
    const int64_t t0 = monotonic_now_ns();
    try {
      const preflight::QosCheck q = preflight::check_qos_graph(spec_, host_);
      spdlog::debug("QoS check took {:.3f} s", ns_to_s(monotonic_now_ns() - t0));
      r.add(preflight::qos_item(q));
    } catch (const std::exception& e) {  // e.g. no DDS domain for the check in this process
      r.add({"qos", preflight::Verdict::warn, std::string("not checked: ") + e.what()});
    }
  }

  void peer_checks(preflight::Report& r) {
    if (spec_.hosts.size() < 2) return;
    std::vector<std::string> others;
    for (const auto& h : spec_.hosts) {
      if (h.name != host_) others.push_back(h.name);
    }
    if (!link_) {
      for (const auto& h : others) {
        r.add({"peer " + h, preflight::Verdict::skip, "this machine's host is unknown; run --check --host NAME"});
      }
      return;
    }
    const double timeout = o_.peer_timeout_s.value_or(o_.check_only ? 5.0 : 60.0);
    const auto ports = runtime::dds_ports(spec_);
    spdlog::info("waiting up to {:.0f} s for host{} {} on DDS (domain {})", timeout, others.size() == 1 ? "" : "s",
                 others.front() + (others.size() > 1 ? ", ..." : ""), spec_.domain);
    const int64_t t0 = monotonic_now_ns();
    const auto peers = link_->wait_for_peers(timeout, &stop_, [&](double elapsed, const std::vector<std::string>& m) {
      spdlog::info("still waiting for host '{}' ({:.0f} s): start `sa launch {} --host {}` there", m.front(), elapsed,
                   spec_.file, m.front());
    });
    const auto& self = link_->self();
    for (const auto& h : others) {
      const runtime::HostSpec* hs = spec_.find_host(h);
      auto it = peers.find(h);
      if (it == peers.end()) {
        r.add({"peer " + h, preflight::Verdict::fail,
               "no answer from host '" + h + "' (" + hs->address + ") on DDS within " +
                   std::to_string(static_cast<int>(timeout)) + " s: is `sa launch " + spec_.file + " --host " + h +
                   "` running there, on domain " + std::to_string(spec_.domain) + "? the firewalls must pass UDP " +
                   std::to_string(ports.unicast_first) + "-" + std::to_string(ports.unicast_last) + " both ways" +
                   (spec_.security.empty()
                        ? std::string()
                        : "; with DDS Security both hosts need credentials from the same `sa security init` "
                          "(this host's identity CA " + self.ca + ") and the same security setting")});
        continue;
      }
      const auto& p = it->second;
      char when[32];
      std::snprintf(when, sizeof(when), "%.2f", ns_to_s(std::max<int64_t>(0, p.first_seen_mono_ns - t0)));
      r.add({"peer " + h, preflight::Verdict::pass,
             "host '" + h + "' (" + hs->address + ") answered after " + when + " s (launcher pid " +
                 std::to_string(p.pid) + ")"});
      if (p.hash != self.hash) {
        r.add({"same deployment", preflight::Verdict::fail,
               "deployment mismatch: this host '" + host_ + "' runs " + self.file + " (" + self.deployment +
                   ", hash " + self.hash + "), host '" + h + "' runs " + p.file + " (" + p.deployment + ", hash " +
                   p.hash + "); start both hosts with the same file and the same --set values"});
      } else {
        r.add({"same deployment", preflight::Verdict::pass,
               "hosts '" + host_ + "' and '" + h + "' both run " + self.file + " (hash " + self.hash + ")"});
      }
      if (p.ca != self.ca) {
        r.add({"same CA", preflight::Verdict::fail,
               "host '" + h + "' uses " + (p.ca.empty() ? std::string("no DDS Security") : "identity CA " + p.ca) +
                   ", this host " + (self.ca.empty() ? std::string("none") : self.ca) +
                   ": copy one `sa security init` directory to both hosts"});
      } else if (!self.ca.empty()) {
        r.add({"same CA", preflight::Verdict::pass, "both hosts' identities are issued by identity CA " + self.ca});
      }
      const auto samples = link_->ping(h, 32, 0.01, 0.5);
      r.add(preflight::clock_item(h, preflight::estimate_clock(samples)));
    }
    if (const auto imp = link_->impostor()) {
      r.add({"one launcher", o_.check_only ? preflight::Verdict::warn : preflight::Verdict::fail,
             "another launcher already runs host '" + host_ + "' (pid " + std::to_string(imp->pid) + ", " + imp->file +
                 ")" + (o_.check_only ? "" : "; stop it first")});
    }
  }

  int finish_check(const preflight::Report& r) {
    std::printf("pre-flight for '%s'%s:\n%s%s\n", spec_.name.c_str(),
                host_.empty() ? "" : (" on host '" + host_ + "'").c_str(), r.format().c_str(), r.summary().c_str());
    std::fflush(stdout);
    linger();
    return r.failed() ? kExitPreflightRefused : 0;
  }

  // Logs the report; false if it refuses the start.
  bool report_before_start(const preflight::Report& r) {
    const bool two_host = !spec_.hosts.empty();
    for (const auto& i : r.items) {
      const std::string line = fmt::format("pre-flight {} {}: {}", preflight::to_string(i.verdict), i.name, i.detail);
      if (i.verdict == preflight::Verdict::fail) {
        spdlog::error("{}", line);
      } else if (i.verdict == preflight::Verdict::warn) {
        spdlog::warn("{}", line);
      } else if (two_host) {
        spdlog::info("{}", line);
      }
    }
    spdlog::info("pre-flight: {}", r.summary());
    return !r.failed();
  }

  int refuse() {
    spdlog::critical("pre-flight failed: refusing to start (details above; `sa launch {} --check` repeats the checks)",
                     spec_.file);
    linger();
    return kExitPreflightRefused;
  }

  // Keep answering the other hosts' hellos for a moment, so that a host checking at the
  // same time also completes its checks (and sees the same mismatch).
  void linger() {
    if (!link_) return;
    const int64_t end = monotonic_now_ns() + 1500 * kNsPerMs;
    while (monotonic_now_ns() < end && !stop_.requested()) sleep_ms(20);
  }

  // ---- supervision -----------------------------------------------------------------

  // Kills a running process whose components stopped publishing sa/status (the
  // process hangs, or its DDS side died); reap() then restarts it per policy.
  void supervise_heartbeats(StatusCollector& status) {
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

  // Says when another host's components all go quiet (host or network lost) and when they return.
  void watch_peers(StatusCollector& status) {
    if (spec_.hosts.size() < 2 || host_.empty()) return;
    const int64_t now = monotonic_now_ns();
    if (now < next_peer_check_) return;
    next_peer_check_ = now + 200 * kNsPerMs;
    if (link_) {
      for (const auto& b : link_->take_byes()) spdlog::warn("host '{}' stopped its launcher ({})", b.host, b.reason);
    }
    const auto snap = status.snapshot();
    for (const auto& h : spec_.hosts) {
      if (h.name == host_) continue;
      int64_t latest = 0;
      bool any_alive = false;
      for (const auto& [name, ch] : snap) {
        if (ch.host != h.name) continue;
        latest = std::max(latest, ch.received_mono_ns);
        any_alive = any_alive || ch.alive;
      }
      if (latest == 0) continue;
      const bool lost = ns_to_s(now - latest) > 3.0 || !any_alive;
      bool& was = peer_lost_[h.name];
      if (lost && !was) {
        spdlog::error("host '{}' LOST: no status from its components for {:.1f} s (network, or its launcher stopped)",
                      h.name, ns_to_s(now - latest));
      } else if (!lost && was) {
        spdlog::info("host '{}' is back", h.name);
      }
      was = lost;
    }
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
        if (it == snap.end() || it->second.state != "ACTIVE" || it->second.pid != c.pid) all = false;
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
    if (!spec_.security.empty()) {
      args.push_back("--security");
      args.push_back(spec_.security);
    }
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
      std::string how = WIFEXITED(st) ? "exited with code " + std::to_string(WEXITSTATUS(st))
                                      : std::string("killed by signal ") + strsignal(WTERMSIG(st));
      if (!c.unhealthy.empty()) how += " (unresponsive: " + c.unhealthy + ")";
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

  void print_status(StatusCollector& status) {
    if (o_.status_interval_s <= 0 && !o_.on_status) return;
    std::map<std::string, int> restarts;
    for (const auto& c : children_) restarts[c.spec->name] = c.restarts;
    auto snap = status.snapshot();
    // This host's processes that are not running: their components' last status would
    // still read ACTIVE until it goes stale.
    for (const auto& c : children_) {
      if (c.running) continue;
      for (const auto& comp : c.spec->components) {
        auto it = snap.find(comp.name);
        if (it == snap.end() || it->second.pid != c.pid) continue;
        it->second.state = c.restart_at_ns != 0 ? "RESTART" : "DOWN";
        it->second.received_mono_ns = monotonic_now_ns();
      }
    }
    std::string table = security_line() + format_status_table(snap, 3.0, restarts);
    // What the operator must notice: processes down, hosts lost, components reporting a loss.
    const int64_t now = monotonic_now_ns();
    for (const auto& c : children_) {
      if (c.running) continue;
      if (c.restart_at_ns != 0) {
        table += fmt::format("! process {}: restarting in {:.1f} s ({}/{})\n", c.spec->name,
                             std::max(0.0, ns_to_s(c.restart_at_ns - now)), c.restarts + 1, c.spec->max_restarts);
      } else if (c.gave_up) {
        table += fmt::format("! process {}: FAILED (not restarted)\n", c.spec->name);
      }
    }
    for (const auto& [host, lost] : peer_lost_) {
      if (lost) table += fmt::format("! host {}: LOST\n", host);
    }
    for (const auto& [name, h] : snap) {
      if (h.detail.find("LOST") != std::string::npos && h.alive) table += fmt::format("! {}: {}\n", name, h.detail);
    }
    if (o_.on_status) o_.on_status(table);
    if (o_.status_interval_s > 0) std::fprintf(stdout, "%s", table.c_str());
    std::fflush(stdout);
  }

  std::string ca_fingerprint() const {
    if (spec_.security.empty()) return {};
    try {
      return security::ca_fingerprint(spec_.security);
    } catch (const std::exception&) {
      return "unreadable";
    }
  }

  // First line of the status table: whether only the project's own participants can command.
  std::string security_line() const {
    if (spec_.security.empty()) {
      return "DDS security: OFF (any participant on domain " + std::to_string(spec_.domain) +
             " can publish; sa security init + --security DIR turn it on)\n";
    }
    const std::string prot = security::recorded_protection(spec_.security);
    return "DDS security: ON (authentication + access control, topics " +
           (prot == "sign" ? std::string("signed") : prot == "encrypt" ? std::string("encrypted")
                                                                       : std::string("?")) +
           "; identity CA " + ca_fingerprint() + ", " + spec_.security + ")\n";
  }

  const LaunchOptions& o_;
  runtime::DeploymentSpec spec_;
  std::string host_;  // this launcher's host ("" for single-host files)
  runtime::StopToken stop_;
  std::vector<Child> children_;
  std::vector<Child*> start_order_;
  std::unique_ptr<preflight::PeerLink> link_;
  std::map<std::string, bool> peer_lost_;
  int64_t next_peer_check_ = 0;
  std::string exe_;
  std::string token_ = make_token();
  uint64_t ignored_shutdowns_ = 0;
};

}  // namespace

int launch(const LaunchOptions& options) {
  try {
    // NaN or a negative limit would never be reached: the deployment would run unbounded.
    if (options.duration_s && !(std::isfinite(*options.duration_s) && *options.duration_s > 0)) {
      throw ConfigError("--duration must be a finite number of seconds > 0");
    }
    Launcher l(options);
    return l.run();
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

int run_process(const std::string& file, const std::string& process, const std::map<std::string, std::string>& vars,
                std::optional<double> duration_s, const std::string& security) {
  init_logging(process);
  catalog::register_all_components();
  try {
    runtime::DeploymentSpec spec = runtime::load_deployment(file, vars);
    runtime::HostOptions ho;
    ho.duration_s = duration_s;
    if (!security.empty()) spec.security = security;
    if (!spec.hosts.empty() && spec.executor == runtime::ExecutorKind::realtime) {
      // The same generated configuration as the launcher and every process of this host.
      const runtime::ProcessSpec* p = spec.find_process(process);
      if (!p) throw ConfigError(file + ": no process named '" + process + "'");
      ho.domain = runtime::host_domain_config(spec, p->host);
    }
    if (!spec.security.empty() && spec.executor == runtime::ExecutorKind::realtime) {
      if (!ho.domain) ho.domain = dds::default_domain_config(spec.domain);
      ho.domain->security = dds::load_identity(spec.security, process);
      spdlog::info("DDS Security: identity '{}' of {}", process, spec.security);
    }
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
