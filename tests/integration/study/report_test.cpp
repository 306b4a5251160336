// The study report's statistics on a hand-written trials.csv (`sa study --report-only`):
// Wilson intervals, McNemar's exact test and the Wilcoxon signed-rank test, each checked
// against numbers worked out by hand and against the definitions recomputed here
// (binomial sums, sign enumeration, the normal approximation), not against scipy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sa/study/metrics.hpp"
#include "sa/test/support.hpp"

namespace {

struct Trial {
  int participant;
  std::string task, method;
  bool ok;
  double t;             // t_entire if ok
  std::string reason;   // if failed
};

std::string level_of(int participant) { return participant < 5 ? "novice" : "expert"; }

// Task A: participants 0-4 novices, 5-9 experts, every method, rep 0. Designed so that
// unilateral vs bilateral has 0/5 discordant pairs and 7 non-zero, untied differences
// (exact Wilcoxon); shared vs bilateral has a tie in |d| (normal approximation).
std::vector<Trial> trials() {
  std::vector<Trial> v;
  const double uni[10] = {20, 30, -1, -1, -1, -1, -1, -1, -1, -1};
  const double bil[10] = {21, 28, 57, 56, 50, 45, 40, -1, -1, -1};
  const double sh[10] = {18, 25, 50, 50, 52, 40, 30, 35, 48, -1};
  const char* uni_fail[10] = {"", "", "never_entered", "never_entered", "never_entered", "jammed", "jammed", "jammed",
                              "too_slow", "safety_stop"};
  const char* bil_fail[10] = {"", "", "", "", "", "", "", "jammed", "timeout", "too_slow"};
  for (int p = 0; p < 10; ++p) {
    v.push_back({p, "A", "unilateral", uni[p] > 0, uni[p], uni_fail[p]});
    v.push_back({p, "A", "bilateral", bil[p] > 0, bil[p], bil_fail[p]});
    v.push_back({p, "A", "shared", sh[p] > 0, sh[p], "safety_stop"});
  }
  // Task C: four novices in every method, and one shared trial without partners.
  const double cu[4] = {-1, -1, 50, -1}, cb[4] = {30, -1, 45, -1}, cs[4] = {20, 40, 35, -1};
  for (int p = 0; p < 4; ++p) {
    v.push_back({p, "C", "unilateral", cu[p] > 0, cu[p], "never_entered"});
    v.push_back({p, "C", "bilateral", cb[p] > 0, cb[p], "jammed"});
    v.push_back({p, "C", "shared", cs[p] > 0, cs[p], "too_slow"});
  }
  v.push_back({4, "C", "shared", true, 33, ""});
  return v;
}

void write_csv(const std::string& path, const std::vector<Trial>& v) {
  std::ofstream out(path);
  out << sa::study::csv_header() << "\n";
  for (const auto& t : v) {
    sa::study::TrialRow r;
    r.participant = t.participant;
    r.level = level_of(t.participant);
    r.task = t.task;
    r.method = t.method;
    r.seed = 1;
    r.success = t.ok;
    r.failure_reason = t.ok ? "" : t.reason;
    r.t_move_s = 5;
    r.t_insert_s = t.ok ? t.t - 5 : -1;
    r.t_entire_s = t.ok ? t.t : 60;
    out << sa::study::to_csv(r) << "\n";
  }
}

double binom_pmf(int k, int n) {
  return std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) - n * std::log(2.0));
}

// McNemar exact: two-sided binomial test at 1/2 on the b + c discordant pairs.
double mcnemar_p(int b, int c) {
  if (b + c == 0) return 1.0;
  double tail = 0;
  for (int i = 0; i <= std::min(b, c); ++i) tail += binom_pmf(i, b + c);
  return std::min(1.0, 2 * tail);
}

struct Signed {
  double w_plus = 0, w_minus = 0, p = 1;
  int n = 0;
  bool ties = false;
};

// Wilcoxon signed-rank from its definition: zeros dropped, average ranks of |d|; p by
// enumerating all 2^n sign assignments (no ties) or the tie-corrected normal approximation.
Signed wilcoxon(std::vector<double> d) {
  d.erase(std::remove(d.begin(), d.end(), 0.0), d.end());
  Signed s;
  s.n = static_cast<int>(d.size());
  if (s.n == 0) return s;
  std::vector<double> rank(d.size());
  double tie_term = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    int below = 0, equal = 0;
    for (double x : d) {
      below += std::fabs(x) < std::fabs(d[i]);
      equal += std::fabs(x) == std::fabs(d[i]);
    }
    rank[i] = below + (equal + 1) / 2.0;
    if (equal > 1) {
      s.ties = true;
      tie_term += (equal * equal * equal - equal) / 48.0 / equal;  // each member adds 1/t of its group
    }
  }
  for (size_t i = 0; i < d.size(); ++i) (d[i] > 0 ? s.w_plus : s.w_minus) += rank[i];
  const double w = std::min(s.w_plus, s.w_minus), n = s.n;
  if (!s.ties) {
    long at_most = 0, at_least = 0;
    for (long mask = 0; mask < (1L << s.n); ++mask) {
      int sum = 0;
      for (int i = 0; i < s.n; ++i) sum += (mask >> i & 1) ? i + 1 : 0;
      at_most += sum <= s.w_plus;
      at_least += sum >= s.w_plus;
    }
    s.p = std::min(1.0, 2.0 * static_cast<double>(std::min(at_most, at_least)) / static_cast<double>(1L << s.n));
  } else {
    const double var = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term;
    const double z = (w - n * (n + 1) / 4.0) / std::sqrt(var);
    s.p = std::erfc(std::fabs(z) / std::sqrt(2.0));
  }
  return s;
}

class StudyReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(sa::test::temp_dir("study_report"));
    write_csv(*dir_ + "/trials.csv", trials());
    const auto r = sa::test::run_command(sa::test::sa_bin() + " study --report-only --out " + *dir_, 120);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static std::string file(const std::string& name) { return sa::test::read_file(*dir_ + "/" + name); }
  static nlohmann::json json(const std::string& name) { return nlohmann::json::parse(file(name)); }
  static const nlohmann::json& row(const nlohmann::json& paired, const std::string& task, const std::string& a,
                                   const std::string& b) {
    for (const auto& c : paired.at("comparisons")) {
      if (c.at("task") == task && c.at("a") == a && c.at("b") == b) return c;
    }
    throw std::runtime_error("no comparison " + task + " " + a + " " + b);
  }
  static inline std::string* dir_ = nullptr;
};

TEST(Wilson, MatchesHandComputedBounds) {
  // 7/10: centre (0.7 + 1.92/10) / 1.384 = 0.6446, half-width 0.2477.
  const auto a = sa::study::wilson_interval(7, 10);
  EXPECT_NEAR(a.low, 0.3968, 5e-5);
  EXPECT_NEAR(a.high, 0.8922, 5e-5);
  // 0/5: [0, z^2 / (n + z^2)] = [0, 3.8415 / 8.8415]; n/n mirrors it.
  const auto none = sa::study::wilson_interval(0, 5);
  EXPECT_NEAR(none.low, 0.0, 1e-12);
  EXPECT_NEAR(none.high, 0.4345, 5e-5);
  const auto all = sa::study::wilson_interval(5, 5);
  EXPECT_NEAR(all.low, 1 - 0.4345, 5e-5);
  EXPECT_NEAR(all.high, 1.0, 1e-12);
  const auto empty = sa::study::wilson_interval(0, 0);
  EXPECT_EQ(empty.low, 0.0);
  EXPECT_EQ(empty.high, 1.0);
}

TEST_F(StudyReport, SummaryCarriesWilsonIntervalsAndCounts) {
  const auto s = json("summary.json");
  const auto& a_bil = s.at("by_task_method").at("A|bilateral");
  EXPECT_EQ(a_bil.at("successes"), 7);
  EXPECT_NEAR(a_bil.at("sr_ci95_low").get<double>(), 0.3968, 1e-4);
  EXPECT_NEAR(a_bil.at("sr_ci95_high").get<double>(), 0.8922, 1e-4);
  EXPECT_EQ(a_bil.at("n_insert"), 7) << "t_insert over the successful trials";
  EXPECT_EQ(a_bil.at("n_move"), 10);
  const auto& expert_uni = s.at("by_level_method").at("expert|unilateral");
  EXPECT_EQ(expert_uni.at("n"), 5);
  EXPECT_NEAR(expert_uni.at("sr_ci95_low").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(expert_uni.at("sr_ci95_high").get<double>(), 0.4345, 1e-4);
}

TEST_F(StudyReport, PairedTestsMatchHandComputations) {
  const auto j = json("paired_tests.json");
  // Unilateral vs bilateral on A: 2 both, 0 unilateral-only, 5 bilateral-only, 3 neither;
  // McNemar p = 2 x (1/2)^5. d = t_bil - t_uni = +1, -2, -3, -4, -10, -15, -20 (three zeros
  // dropped): W+ = 1, and of the 2^7 sign patterns only {} and {1} reach W+ <= 1: p = 4/128.
  const auto& ub = row(j, "A", "unilateral", "bilateral");
  EXPECT_EQ(ub.at("pairs"), 10);
  EXPECT_EQ(ub.at("success").at("both"), 2);
  EXPECT_EQ(ub.at("success").at("a_only"), 0);
  EXPECT_EQ(ub.at("success").at("b_only"), 5);
  EXPECT_EQ(ub.at("success").at("neither"), 3);
  EXPECT_NEAR(ub.at("success").at("p").get<double>(), 0.0625, 1e-12);
  EXPECT_EQ(ub.at("t_entire").at("n_nonzero"), 7);
  EXPECT_EQ(ub.at("t_entire").at("w_plus"), 1.0);
  EXPECT_EQ(ub.at("t_entire").at("w_minus"), 27.0);
  EXPECT_EQ(ub.at("t_entire").at("method"), "exact");
  EXPECT_NEAR(ub.at("t_entire").at("p").get<double>(), 0.03125, 1e-12);
  EXPECT_NEAR(ub.at("t_entire").at("median_diff_s").get<double>(), -2.5, 1e-9);
  // Bilateral vs shared on A: |d| = 3, 3, 7, 6, 2, 5, 10, 25, 12 (one zero dropped) ties at 3:
  // W+ = 1 (the +2); z = (1 - 22.5) / sqrt(9*10*19/24 - (8-2)/48) = -2.5494, p = 0.01079.
  const auto& bs = row(j, "A", "bilateral", "shared");
  EXPECT_EQ(bs.at("t_entire").at("method"), "approx");
  EXPECT_EQ(bs.at("t_entire").at("w_plus"), 1.0);
  EXPECT_NEAR(bs.at("t_entire").at("p").get<double>(), 0.01079, 1e-5);
  EXPECT_NEAR(bs.at("success").at("p").get<double>(), 0.5, 1e-12) << "0 vs 2 discordant";
  // Pooled: the unpartnered shared trial of C does not pair.
  EXPECT_EQ(row(j, "all", "unilateral", "shared").at("pairs"), 14);
}

TEST_F(StudyReport, EveryComparisonFollowsTheDefinitions) {
  const auto j = json("paired_tests.json");
  const auto v = trials();
  std::map<std::string, std::vector<double>> holm_input;  // family|test -> p in row order
  for (const auto& c : j.at("comparisons")) {
    const std::string task = c.at("task"), a = c.at("a"), b = c.at("b");
    int both = 0, a_only = 0, b_only = 0, neither = 0, pairs = 0;
    std::vector<double> d;
    for (const auto& x : v) {
      if (x.method != a || (task != "all" && x.task != task)) continue;
      for (const auto& y : v) {
        if (y.method != b || y.task != x.task || y.participant != x.participant) continue;
        ++pairs;
        (x.ok && y.ok ? both : x.ok ? a_only : y.ok ? b_only : neither)++;
        d.push_back((y.ok ? y.t : 60.0) - (x.ok ? x.t : 60.0));
      }
    }
    const std::string where = task + " " + a + " vs " + b;
    EXPECT_EQ(c.at("pairs"), pairs) << where;
    EXPECT_EQ(c.at("success").at("both"), both) << where;
    EXPECT_EQ(c.at("success").at("a_only"), a_only) << where;
    EXPECT_EQ(c.at("success").at("b_only"), b_only) << where;
    EXPECT_EQ(c.at("success").at("neither"), neither) << where;
    EXPECT_NEAR(c.at("success").at("p").get<double>(), mcnemar_p(a_only, b_only), 1e-12) << where;
    const Signed w = wilcoxon(d);
    const auto& t = c.at("t_entire");
    EXPECT_EQ(t.at("n_nonzero"), w.n) << where;
    if (w.n > 0) {
      EXPECT_EQ(t.at("w_plus").get<double>(), w.w_plus) << where;
      EXPECT_EQ(t.at("w_minus").get<double>(), w.w_minus) << where;
      EXPECT_EQ(t.at("method"), w.ties ? "approx" : "exact") << where;
      EXPECT_NEAR(t.at("p").get<double>(), w.p, 1e-9) << where;
    }
    const std::string family = task == "all" ? "pooled" : "per-task";
    holm_input[family + "|success"].push_back(c.at("success").at("p").get<double>());
    holm_input[family + "|t_entire"].push_back(w.n > 0 ? t.at("p").get<double>() : -1);
  }
  // Holm: the i-th smallest of m p-values becomes max over j <= i of min(1, (m - j + 1) p_(j)).
  std::map<std::string, size_t> seen;
  for (const auto& c : j.at("comparisons")) {
    const std::string family = c.at("task") == "all" ? "pooled" : "per-task";
    const size_t i = seen[family]++;
    for (const char* test : {"success", "t_entire"}) {
      std::vector<double> ps;
      for (double p : holm_input[family + "|" + test]) {
        if (p >= 0) ps.push_back(p);
      }
      const double p = holm_input[family + "|" + test][i];
      if (p < 0) continue;
      std::sort(ps.begin(), ps.end());
      double adjusted = 0;
      for (size_t k = 0; k < ps.size() && ps[k] <= p; ++k) {
        adjusted = std::max(adjusted, std::min(1.0, static_cast<double>(ps.size() - k) * ps[k]));
      }
      EXPECT_NEAR(c.at(test).at("p_holm").get<double>(), adjusted, 1e-12) << family << " " << test << " " << i;
    }
  }
}

TEST_F(StudyReport, ReportShowsIntervalsCountsEfficiencyAndFailureReasons) {
  const std::string md = file("report.md");
  auto has = [&md](const std::string& s) { return md.find(s) != std::string::npos; };
  EXPECT_TRUE(has("| A | 20 % [6–51] (2/10) | 70 % [40–89] (7/10) | 90 % [60–98] (9/10) |")) << md;
  // Stage times say over how many trials: A bilateral has 7 successes (t_insert), 10 trials.
  EXPECT_TRUE(has("| A | bilateral | 7 | ")) << md;
  // eta_c = SR / mean t_entire x 60; expert unilateral: 0 successes in 5 trials.
  EXPECT_TRUE(has("## Data-collection efficiency eta_c per method and level")) << md;
  EXPECT_TRUE(has("| unilateral | ")) << md;
  EXPECT_TRUE(has(" 0.00 (n=5) |")) << md;
  EXPECT_TRUE(has("## Paired comparisons between methods")) << md;
  EXPECT_TRUE(has("| A | unilateral | bilateral | 10 | 2 | 0 | 5 | 3 | 0.0625 |")) << md;
  // Failure reasons: whatever strings the CSV holds, one column each in sorted order.
  EXPECT_TRUE(has("| task | method | n | failed | jammed | never_entered | safety_stop | timeout | too_slow |")) << md;
  EXPECT_TRUE(has("| A | unilateral | 10 | 8 | 3 | 3 | 1 | 0 | 1 |")) << md;
  EXPECT_TRUE(has("| all tasks | unilateral | 14 | 11 | 3 | 6 | 1 | 0 | 1 |")) << md;
  EXPECT_TRUE(has("## Success within time")) << md;
  // The sanity checks of a person's behaviour, from the same rows: 2 safety stops in 43
  // trials; experts on A in bilateral 2 of 5; expert / novice medians with failures at 60 s.
  EXPECT_TRUE(has("| safety stops ≤ 2 % of all trials | 2/43 (4.7 %) | **no** |")) << md;
  EXPECT_TRUE(has("| bilateral: experts succeed on task A in ≥ 90 % | 2/5 (40 %) | **no** |")) << md;
  EXPECT_TRUE(has("| unilateral: experts' median t_entire ≤ novices' | 60.0 / 60.0 s (successful only: – / 30.0 (n=3)) | "
                  "yes |"))
      << md;
  for (const char* f : {"success_rate.png", "stage_times.png", "levels.png", "success_within_time.png"}) {
    EXPECT_FALSE(file(f).empty()) << f;
  }
}

}  // namespace
