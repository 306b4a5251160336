#include "sa/study/study_runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"
#include "sa/study/metrics.hpp"

namespace sa::study {
namespace {

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  std::string output;
  const PlannedTrial* trial = nullptr;
  int64_t started_ns = 0;
};

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted.store(true); }

void print_progress(int done, int total, int skipped, double elapsed_s, double sim_s, bool final) {
  const int ran = done - skipped;
  const double rate = elapsed_s > 0 ? ran / elapsed_s : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  std::string bar(static_cast<size_t>(filled), '=');
  bar.resize(width, ' ');
  const bool tty = isatty(STDERR_FILENO);
  std::fprintf(stderr, "%s[%s] %d/%d trials  %.1f trials/min  %.0fx real time  ETA %dm%02ds%s", tty ? "\r" : "",
               bar.c_str(), done, total, 60.0 * rate, elapsed_s > 0 ? sim_s / elapsed_s : 0.0,
               static_cast<int>(eta) / 60, static_cast<int>(eta) % 60, (final || !tty) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace

std::vector<TrialRow> read_trials(const std::string& path) {
  std::vector<TrialRow> rows;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      first = false;
      if (line == csv_header()) continue;
      throw ConfigError(path + ": not a trials.csv of this version (header differs)");
    }
    if (!line.empty()) rows.push_back(from_csv(line));
  }
  return rows;
}

namespace {

// The deployment variables every trial ran with (--set): a resumed study keeps them.
void keep_vars(const StudyRun& run) {
  std::string vars;
  for (const auto& [k, v] : run.config.vars) vars += k + "=" + v + "\n";
  const std::string vars_file = run.out_dir + "/vars.txt";
  if (std::filesystem::exists(vars_file)) {
    std::ifstream in(vars_file);
    const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (before != vars) {
      throw ConfigError(run.out_dir + " holds a study run with other --set variables (" + vars_file +
                        "); use another --out");
    }
  } else {
    std::ofstream(vars_file) << vars;
  }
}

// Runs `sa trial ... --json` for `trial` in a child whose stdout `w` reads.
void spawn_trial(Worker& w, const PlannedTrial* trial, const std::string& self_exe) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw RuntimeError(std::string("pipe: ") + std::strerror(errno));
  w.trial = trial;
  const std::string args = to_arguments(w.trial->spec);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDERR_FILENO);
    setenv("SA_LOG_LEVEL", "warn", 1);
    const std::string cmd = self_exe + " trial " + args + " --json";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  // Non-blocking: the loop below reads every worker's pipe after poll(); a blocking read
  // on a worker still running would stall the others' turnover until it printed.
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  w.pid = pid;
  w.fd = fds[0];
  w.output.clear();
  w.started_ns = monotonic_now_ns();
}

// The result a finished trial printed, if it exited cleanly and the result parses.
std::optional<TrialResult> trial_result(const Worker& w, int st) {
  // `sa trial --json` prints the result as its last line (a label may hold '{').
  std::string last = w.output;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  if (!(WIFEXITED(st) && WEXITSTATUS(st) == 0 && !last.empty())) return std::nullopt;
  try {
    return parse_trial_json(last);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\ntrial %s: %s\n", w.trial->key().c_str(), e.what());
  }
  return std::nullopt;
}

// Reads what `w` printed; at EOF reaps it and appends its row to `out`. True when it finished.
bool collect(Worker& w, std::ofstream& out, StudyOutcome& o) {
  char buf[4096];
  ssize_t n;
  while ((n = read(w.fd, buf, sizeof(buf))) > 0) w.output.append(buf, static_cast<size_t>(n));
  if (n != 0) return false;
  close(w.fd);
  w.fd = -1;
  int st = 0;
  waitpid(w.pid, &st, 0);
  w.pid = -1;
  const std::optional<TrialResult> r = trial_result(w, st);
  if (r) {
    TrialRow row;
    static_cast<TrialMetrics&>(row) = *r;
    row.participant = static_cast<int>(w.trial->spec.participant);
    row.level = w.trial->spec.level;
    row.task = w.trial->spec.task;
    row.method = w.trial->spec.method;
    row.rep = w.trial->rep;
    row.seed = w.trial->spec.seed;
    out << to_csv(row) << "\n" << std::flush;
    o.sim_s += r->sim_time_s;
    ++o.ran;
  } else {
    ++o.failed_to_run;
    std::fprintf(stderr, "\ntrial %s did not complete (exit %d); it will run again on resume\n",
                 w.trial->key().c_str(), WIFEXITED(st) ? WEXITSTATUS(st) : -1);
  }
  return true;
}

}  // namespace

StudyOutcome run_study(const StudyRun& run) {
  StudyOutcome o;
  const auto plan = plan_study(run.config);
  o.planned = static_cast<int>(plan.size());
  std::filesystem::create_directories(run.out_dir);
  keep_vars(run);
  const std::string csv = run.out_dir + "/trials.csv";
  std::set<std::string> done;
  for (const auto& r : read_trials(csv)) {
    done.insert(r.level + "/" + std::to_string(r.participant) + "/" + r.task + "/" + r.method + "/" + std::to_string(r.rep));
  }
  const bool fresh = !std::filesystem::exists(csv);
  std::ofstream out(csv, std::ios::app);
  if (!out) throw RuntimeError("cannot write " + csv);
  if (fresh) out << csv_header() << "\n" << std::flush;

  std::vector<const PlannedTrial*> todo;
  for (const auto& t : plan) {
    if (done.count(t.key())) {
      ++o.skipped;
    } else {
      todo.push_back(&t);
    }
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const int64_t t0 = monotonic_now_ns();
  std::vector<Worker> workers(static_cast<size_t>(std::max(1, run.jobs)));
  size_t next = 0;
  int finished = o.skipped;
  int64_t last_progress = 0;
  if (run.progress && o.skipped > 0) {
    std::fprintf(stderr, "resuming: %d of %d trials already in %s\n", o.skipped, o.planned, csv.c_str());
  }
  while (!g_interrupted.load() && (next < todo.size() || std::any_of(workers.begin(), workers.end(), [](const Worker& w) { return w.pid > 0; }))) {
    for (auto& w : workers) {
      if (w.pid <= 0 && next < todo.size()) spawn_trial(w, todo[next++], run.self_exe);
    }
    std::vector<pollfd> pfds;
    for (auto& w : workers) {
      if (w.fd >= 0) pfds.push_back(pollfd{w.fd, POLLIN, 0});
    }
    if (!pfds.empty()) poll(pfds.data(), pfds.size(), 200);
    for (auto& w : workers) {
      if (w.fd >= 0 && collect(w, out, o)) ++finished;
    }
    const int64_t now = monotonic_now_ns();
    if (run.progress && now - last_progress > kNsPerSec) {
      print_progress(finished, o.planned, o.skipped, ns_to_s(now - t0), o.sim_s, false);
      last_progress = now;
    }
  }
  if (g_interrupted.load()) {
    for (auto& w : workers) {
      if (w.pid > 0) {
        kill(w.pid, SIGTERM);
        waitpid(w.pid, nullptr, 0);
      }
    }
    std::fprintf(stderr, "\ninterrupted: %d trials saved in %s; run the same command again to resume\n", finished, csv.c_str());
  }
  o.wall_s = ns_to_s(monotonic_now_ns() - t0);
  if (run.progress) print_progress(finished, o.planned, o.skipped, o.wall_s, o.sim_s, true);
  return o;
}

}  // namespace sa::study
