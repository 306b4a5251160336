#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "sa/common/paths.hpp"
#include "sa/study/metrics.hpp"
#include "sa/study/study_runner.hpp"

namespace sa::study {
namespace {

std::string num(double x, int prec = 3) {
  if (x < 0) return "null";
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", prec, x);
  return b;
}

// A statistic rounded to `prec` decimals; negative values mean "none" (null).
nlohmann::ordered_json value(double x, int prec = 3) {
  if (x < 0) return nullptr;
  const double scale = std::pow(10.0, prec);
  return std::round(x * scale) / scale;
}

nlohmann::ordered_json stats_json(const Stats& s) {
  return {{"n", s.n},
          {"successes", s.successes},
          {"success_rate", value(s.success_rate, 4)},
          {"sr_ci95_low", value(s.sr_ci_low, 4)},
          {"sr_ci95_high", value(s.sr_ci_high, 4)},
          {"n_move", s.n_move},
          {"t_move_mean_s", value(s.t_move_mean)},
          {"t_move_median_s", value(s.t_move_median)},
          {"n_insert", s.n_insert},
          {"t_insert_mean_s", value(s.t_insert_mean)},
          {"t_insert_median_s", value(s.t_insert_median)},
          {"t_insert_q1_s", value(s.t_insert_q1)},
          {"t_insert_q3_s", value(s.t_insert_q3)},
          {"t_entire_mean_s", value(s.t_entire_mean)},
          {"t_entire_median_s", value(s.t_entire_median)},
          {"t_entire_q1_s", value(s.t_entire_q1)},
          {"t_entire_q3_s", value(s.t_entire_q3)},
          {"efficiency_per_min", value(s.efficiency, 4)}};
}

// Group keys ("C|shared") are written as the library escapes them: a task given as a path
// may hold quotes or backslashes.
nlohmann::ordered_json group_json(const std::map<std::string, Stats>& g) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : g) j[k] = stats_json(v);
  return j;
}

std::string fmt_time(double median, double q1, double q3) {
  if (median < 0) return "–";
  char b[64];
  std::snprintf(b, sizeof(b), "%.1f [%.1f–%.1f]", median, q1, q3);
  return b;
}

// "70 % [40–89] (7/10)": the rate, its 95 % Wilson interval, the counts.
std::string fmt_rate(const Stats& s) {
  char b[96];
  std::snprintf(b, sizeof(b), "%.0f %% [%.0f–%.0f] (%d/%d)", 100 * s.success_rate, 100 * s.sr_ci_low,
                100 * s.sr_ci_high, s.successes, s.n);
  return b;
}

std::string fmt_p(const nlohmann::json& p) {
  if (!p.is_number()) return "–";
  const double v = p.get<double>();
  if (v < 0.001) return "< 0.001";
  char b[32];
  std::snprintf(b, sizeof(b), "%.3g", v);
  return b;
}

// Paired comparisons (tools/study/stats_study.py, scipy): McNemar and Wilcoxon per task and pooled.
void write_paired(std::ostream& md, const nlohmann::json& j, double limit) {
  md << "## Paired comparisons between methods\n\nEach participant meets every method, so trials pair across methods "
        "by (level, participant, task, rep). Success: McNemar's exact test (two-sided binomial test on the discordant "
        "pairs). t_entire (failures count as "
     << num(limit, 0)
     << " s): Wilcoxon signed-rank test on t_B − t_A, two-sided, zero differences dropped; exact null distribution "
        "for at most "
     << j.value("exact_max_n", 50)
     << " non-zero differences without ties, else the normal approximation with tie correction (marked approx). "
        "Holm-adjusted p within each family (per-task rows; pooled rows). Negative Δ: B is faster.\n\n"
        "| task | A | B | pairs | both succeed | A only | B only | neither | McNemar p | p (Holm) | median Δt_entire "
        "(s) | n ≠ 0 | W+ / W− | Wilcoxon p | p (Holm) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : j.at("comparisons")) {
    const auto& s = c.at("success");
    const auto& t = c.at("t_entire");
    const std::string task = c.at("task").get<std::string>();
    const auto med = t.at("median_diff_s");
    md << "| " << (task == "all" ? "all tasks" : task) << " | " << c.at("a").get<std::string>() << " | "
       << c.at("b").get<std::string>() << " | " << c.at("pairs").get<int>() << " | " << s.at("both").get<int>() << " | "
       << s.at("a_only").get<int>() << " | " << s.at("b_only").get<int>() << " | " << s.at("neither").get<int>() << " | "
       << fmt_p(s.at("p")) << " | " << fmt_p(s.at("p_holm")) << " | "
       << (med.is_number() ? (med.get<double>() < 0 ? "−" + num(-med.get<double>(), 1) : num(med.get<double>(), 1))
                           : "–")
       << " | " << t.at("n_nonzero").get<int>() << " | "
       << (t.at("w_plus").is_number()
               ? num(t.at("w_plus").get<double>(), 1) + " / " + num(t.at("w_minus").get<double>(), 1)
               : "–")
       << " | " << fmt_p(t.at("p")) << (t.value("method", nlohmann::json()) == "approx" ? " (approx)" : "") << " | "
       << fmt_p(t.at("p_holm")) << " |\n";
  }
  md << "\n";
}

// The study's groups and orders that report.md's sections share.
struct Report {
  std::ostream& md;
  const std::vector<TrialRow>& rows;
  double limit;
  const std::map<std::string, Stats>& by_tm;
  const std::map<std::string, Stats>& by_lm;
  const std::map<std::string, Stats>& by_m;
  const std::map<std::string, Stats>& by_mtl;
  const std::set<std::string>& tasks;
  const std::vector<std::string>& method_order;  // in their natural order
  const std::vector<std::string>& level_order;

  void header(const std::vector<std::string>& cols) {
    md << "|";
    for (const auto& c : cols) md << " " << c << " |";
    md << "\n|";
    for (size_t i = 0; i < cols.size(); ++i) md << "---|";
    md << "\n";
  }

  void intro(const StudyOutcome* outcome) {
    md << "# SharedAssembly user study (simulated operators)\n\n";
    md << rows.size() << " trials; time limit " << limit << " s (failed trials count as " << limit
       << " s in t_entire). Metrics as SPEC §5: SR = successes / trials, with its 95 % Wilson score interval in "
          "brackets; t_move = start to first contact near the hole (trials that made contact); t_insert = first "
          "contact to completion (successful trials); eta_c = SR / mean t_entire x 60 (successful demonstrations per "
          "minute). Times: median [Q1–Q3]; n = trials behind each statistic.\n\n";
    if (outcome && outcome->ran > 0) {
      md << "Run: " << outcome->ran << " trials in " << num(outcome->wall_s, 1) << " s wall ("
         << num(outcome->sim_s, 1) << " s simulated, "
         << num(outcome->wall_s > 0 ? outcome->sim_s / outcome->wall_s : 0, 1) << "x real time over all workers).\n\n";
    }
  }

  void success_rate() {
    md << "## Success rate per task and method\n\nSR [95 % Wilson interval] (successes/trials).\n\n";
    std::vector<std::string> cols = {"task"};
    cols.insert(cols.end(), method_order.begin(), method_order.end());
    header(cols);
    for (const auto& t : tasks) {
      md << "| " << t << " |";
      for (const auto& m : method_order) {
        auto it = by_tm.find(t + "|" + m);
        md << " " << (it == by_tm.end() ? "–" : fmt_rate(it->second)) << " |";
      }
      md << "\n";
    }
    md << "| all tasks |";
    for (const auto& m : method_order) md << " " << fmt_rate(by_m.at(m)) << " |";
    md << "\n\n![success rate](success_rate.png)\n\n";
  }

  void stage_times() {
    md << "## Stage times per task and method\n\nt_insert over successful trials, t_move over trials that made "
          "contact, t_entire over all trials (failures as "
       << num(limit, 0) << " s).\n\n";
    header({"task", "method", "t_insert n", "t_insert mean (s)", "t_insert median [IQR]", "t_entire n",
            "t_entire mean (s)", "t_entire median [IQR]", "t_move n", "t_move mean (s)"});
    for (const auto& t : tasks) {
      for (const auto& m : method_order) {
        auto it = by_tm.find(t + "|" + m);
        if (it == by_tm.end()) continue;
        const Stats& s = it->second;
        md << "| " << t << " | " << m << " | " << s.n_insert << " | "
           << (s.t_insert_mean < 0 ? "–" : num(s.t_insert_mean, 1)) << " | "
           << fmt_time(s.t_insert_median, s.t_insert_q1, s.t_insert_q3) << " | " << s.n << " | "
           << num(s.t_entire_mean, 1) << " | " << fmt_time(s.t_entire_median, s.t_entire_q1, s.t_entire_q3) << " | "
           << s.n_move << " | " << (s.t_move_mean < 0 ? "–" : num(s.t_move_mean, 1)) << " |\n";
      }
    }
    md << "\n![stage times](stage_times.png)\n\n";
  }

  // Success within time: the fraction of trials that had succeeded by t.
  void success_within_time() {
    md << "## Success within time\n\nFraction of trials (all tasks and levels) that succeeded by time t.\n\n";
    std::vector<std::string> cols = {"method", "n"};
    for (int q = 1; q <= 4; ++q) cols.push_back("by " + num(limit * q / 4, 0) + " s");
    header(cols);
    for (const auto& m : method_order) {
      int n = 0;
      std::vector<double> done;
      for (const auto& r : rows) {
        if (r.method != m) continue;
        ++n;
        if (r.success) done.push_back(r.t_entire_s);
      }
      md << "| " << m << " | " << n << " |";
      for (int q = 1; q <= 4; ++q) {
        const double t = limit * q / 4;
        const auto k = std::count_if(done.begin(), done.end(), [t](double x) { return x <= t; });
        md << " " << num(100.0 * static_cast<double>(k) / n, 0) << " % |";
      }
      md << "\n";
    }
    md << "\n![success within time](success_within_time.png)\n\n";
  }

  // Success rate and eta_c per experience level.
  void levels() {
    md << "## Success rate per experience level\n\n";
    header({"level", "method", "SR [95 % CI] (k/n)", "t_entire n", "mean t_entire (s)"});
    for (const auto& l : level_order) {
      for (const auto& m : method_order) {
        auto it = by_lm.find(l + "|" + m);
        if (it == by_lm.end()) continue;
        md << "| " << l << " | " << m << " | " << fmt_rate(it->second) << " | " << it->second.n << " | "
           << num(it->second.t_entire_mean, 1) << " |\n";
      }
    }
    md << "\n## Data-collection efficiency eta_c per method and level\n\neta_c = SR / mean t_entire x 60 (successful "
          "demonstrations per minute), over n trials.\n\n";
    std::vector<std::string> cols = {"method"};
    cols.insert(cols.end(), level_order.begin(), level_order.end());
    cols.emplace_back("all levels");
    header(cols);
    for (const auto& m : method_order) {
      md << "| " << m << " |";
      for (const auto& l : level_order) {
        auto it = by_lm.find(l + "|" + m);
        md << " "
           << (it == by_lm.end() ? "–" : num(it->second.efficiency, 2) + " (n=" + std::to_string(it->second.n) + ")")
           << " |";
      }
      md << " " << num(by_m.at(m).efficiency, 2) << " (n=" << by_m.at(m).n << ") |\n";
    }
    md << "\n![levels](levels.png)\n\n";
  }

  // What happened at the hole: entered the bore, jams, skill time (inside / outside the bore).
  void contact() {
    md << "## Contact and skill per task and method\n\nPer-trial means over n trials; peak force median; deepest "
          "penetration over the group.\n\n";
    header({"task", "method", "n", "entered the bore", "jams per trial", "eta on (s)", "eta on outside the bore (s)",
            "peak force median (N)", "deepest penetration (mm)"});
    for (const auto& t : tasks) {
      for (const auto& m : method_order) {
        int n = 0, entered = 0;
        double jams = 0, eta = 0, eta_out = 0, penetration = 0;
        std::vector<double> peaks;
        for (const auto& r : rows) {
          if (r.task != t || r.method != m) continue;
          ++n;
          entered += r.entered_bore ? 1 : 0;
          jams += r.jam_count;
          eta += r.eta_active_s;
          eta_out += r.eta_active_outside_bore_s;
          penetration = std::max(penetration, r.max_penetration_mm);
          peaks.push_back(r.max_contact_force_n);
        }
        if (n == 0) continue;
        std::sort(peaks.begin(), peaks.end());
        md << "| " << t << " | " << m << " | " << n << " | " << num(100.0 * entered / n, 0) << " % (" << entered
           << "/" << n << ") | " << num(jams / n, 2) << " | " << num(eta / n, 1) << " | " << num(eta_out / n, 1)
           << " | " << num(peaks[peaks.size() / 2], 1) << " | " << num(penetration, 4) << " |\n";
      }
    }
    md << "\n";
  }

  // Failure reasons per task and method: one column per reason string found in trials.csv.
  // What a person's behaviour meets at a real bench (issue 16), measured here as evidence
  // about the model; they are checks, not targets (no parameter is set from them).
  void sanity() {
    md << "## Sanity checks of the simulated people\n\nChecks that people's behaviour meets; measured, not "
          "tuned to. t_entire medians count failures as the time limit (as SPEC §5); the median over successful "
          "trials only is given beside it.\n\n";
    header({"check", "measured", "holds"});
    auto yes = [](bool b) { return b ? "yes" : "**no**"; };
    int stops = 0;
    for (const auto& r : rows) stops += r.failure_reason == "safety_stop";
    const double stop_rate = rows.empty() ? 0.0 : static_cast<double>(stops) / static_cast<double>(rows.size());
    md << "| safety stops ≤ 2 % of all trials | " << stops << "/" << rows.size() << " (" << num(100 * stop_rate, 1)
       << " %) | " << yes(stop_rate <= 0.02) << " |\n";
    auto median_success = [&](const std::string& level, const std::string& method) {
      std::vector<double> t;
      for (const auto& r : rows) {
        if (r.success && r.level == level && r.method == method) t.push_back(r.t_entire_s);
      }
      if (t.empty()) return std::string("–");
      std::sort(t.begin(), t.end());
      const size_t n = t.size();
      return num(n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]), 1) + " (n=" + std::to_string(n) + ")";
    };
    for (const auto& m : method_order) {
      if (const auto a = by_mtl.find(m + "|A|expert"); a != by_mtl.end()) {
        md << "| " << m << ": experts succeed on task A in ≥ 90 % | " << a->second.successes << "/" << a->second.n
           << " (" << num(100 * a->second.success_rate, 0) << " %) | " << yes(a->second.success_rate >= 0.9) << " |\n";
      }
      const auto e = by_lm.find("expert|" + m), nv = by_lm.find("novice|" + m);
      if (e == by_lm.end() || nv == by_lm.end()) continue;
      md << "| " << m << ": experts' SR ≥ novices' − 5 points | " << num(100 * e->second.success_rate, 1) << " / "
         << num(100 * nv->second.success_rate, 1) << " % | "
         << yes(e->second.success_rate >= nv->second.success_rate - 0.05) << " |\n";
      md << "| " << m << ": experts' median t_entire ≤ novices' | " << num(e->second.t_entire_median, 1) << " / "
         << num(nv->second.t_entire_median, 1) << " s (successful only: " << median_success("expert", m) << " / "
         << median_success("novice", m) << ") | " << yes(e->second.t_entire_median <= nv->second.t_entire_median)
         << " |\n";
    }
    md << "\n";
  }

  void failure_reasons() {
    std::set<std::string> reasons;
    std::map<std::string, std::map<std::string, int>> failures;  // "task|method" -> reason -> count
    for (const auto& r : rows) {
      if (r.success) continue;
      const std::string reason = r.failure_reason.empty() ? "(none)" : r.failure_reason;
      reasons.insert(reason);
      ++failures[r.task + "|" + r.method][reason];
      ++failures["all tasks|" + r.method][reason];
    }
    if (reasons.empty()) return;
    md << "## Failure reasons per task and method\n\nFailed trials by `failure_reason`, out of n trials.\n\n";
    std::vector<std::string> cols = {"task", "method", "n", "failed"};
    cols.insert(cols.end(), reasons.begin(), reasons.end());
    header(cols);
    auto row = [&](const std::string& task, const std::string& m, int n) {
      const auto& f = failures[task + "|" + m];
      int failed = 0;
      for (const auto& [reason, k] : f) failed += k;
      md << "| " << task << " | " << m << " | " << n << " | " << failed << " |";
      for (const auto& reason : reasons) {
        const auto it = f.find(reason);
        md << " " << (it == f.end() ? 0 : it->second) << " |";
      }
      md << "\n";
    };
    for (const auto& t : tasks) {
      for (const auto& m : method_order) {
        if (const auto it = by_tm.find(t + "|" + m); it != by_tm.end()) row(t, m, it->second.n);
      }
    }
    for (const auto& m : method_order) row("all tasks", m, by_m.at(m).n);
    md << "\n";
  }
};

void write_summary_json(const std::string& out_dir, size_t trials, double limit,
                        const std::map<std::string, Stats>& by_m, const std::map<std::string, Stats>& by_tm,
                        const std::map<std::string, Stats>& by_lm, const std::map<std::string, Stats>& by_mtl,
                        const StudyOutcome* outcome) {
  nlohmann::ordered_json j = {{"trials", trials},
                              {"time_limit_s", limit},
                              {"by_method", group_json(by_m)},
                              {"by_task_method", group_json(by_tm)},
                              {"by_level_method", group_json(by_lm)},
                              {"by_method_task_level", group_json(by_mtl)}};
  if (outcome) {
    j["run"] = {{"planned", outcome->planned}, {"ran", outcome->ran}, {"skipped", outcome->skipped},
                {"wall_s", value(outcome->wall_s, 1)}, {"sim_s", value(outcome->sim_s, 1)}};
  }
  std::ofstream(out_dir + "/summary.json") << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace

std::string write_report(const std::string& out_dir, const StudyConfig& config, const StudyOutcome* outcome) {
  const auto rows = read_trials(out_dir + "/trials.csv");
  const double limit = config.time_limit_s;
  const auto by_tm = group_stats(rows, {"task", "method"}, limit);
  const auto by_lm = group_stats(rows, {"level", "method"}, limit);
  const auto by_mtl = group_stats(rows, {"method", "task", "level"}, limit);
  const auto by_m = group_stats(rows, {"method"}, limit);
  std::set<std::string> tasks, methods, levels;
  for (const auto& r : rows) {
    tasks.insert(r.task);
    methods.insert(r.method);
    levels.insert(r.level);
  }
  // Methods and levels in their natural order.
  std::vector<std::string> method_order, level_order;
  for (const char* m : {"unilateral", "bilateral", "shared"}) {
    if (methods.count(m)) method_order.emplace_back(m);
  }
  for (const char* l : {"novice", "intermediate", "expert"}) {
    if (levels.count(l)) level_order.emplace_back(l);
  }
  write_summary_json(out_dir, rows.size(), limit, by_m, by_tm, by_lm, by_mtl, outcome);

  // Paired tests (scipy) into paired_tests.json, plots (matplotlib) from summary.json and trials.csv.
  const std::string paired_path = out_dir + "/paired_tests.json";
  std::filesystem::remove(paired_path);  // a stale file must not pass for this run's tests
  const std::string stats_cmd = "/usr/bin/python3 " + project_path("tools/study/stats_study.py") + " '" + out_dir +
                                "' " + num(limit, 3) + " 2>&1";
  const int stats_rc = rows.empty() ? 0 : std::system(stats_cmd.c_str());
  const std::string plot = "/usr/bin/python3 " + project_path("tools/study/plot_study.py") + " '" + out_dir + "' 2>&1";
  const int plot_rc = std::system(plot.c_str());

  const std::string path = out_dir + "/report.md";
  std::ofstream md(path);
  Report report{md, rows, limit, by_tm, by_lm, by_m, by_mtl, tasks, method_order, level_order};
  report.intro(outcome);
  report.success_rate();
  report.stage_times();
  report.success_within_time();
  report.levels();
  if (stats_rc == 0 && std::filesystem::exists(paired_path)) {
    std::ifstream in(paired_path);
    write_paired(md, nlohmann::json::parse(in), limit);
  } else if (!rows.empty()) {
    md << "(paired comparisons could not be computed: python3-scipy missing?)\n\n";
  }
  report.contact();
  report.failure_reasons();
  report.sanity();
  if (plot_rc != 0) md << "(plots could not be drawn: python3-matplotlib missing?)\n";
  md << "Data: `trials.csv` (one row per trial), `summary.json` (all groups), `paired_tests.json` (paired "
        "comparisons).\n";
  return path;
}

}  // namespace sa::study
