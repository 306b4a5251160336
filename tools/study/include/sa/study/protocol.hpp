#pragma once
// The study protocol (SPEC §5): participants per level, tasks, methods, repetitions, and
// a randomized trial order per participant.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sa/study/trial_runner.hpp"

namespace sa::study {

struct StudyConfig {
  std::vector<std::pair<std::string, int>> participants{{"novice", 11}, {"intermediate", 10}, {"expert", 8}};
  std::vector<std::string> tasks{"A", "B", "C", "D", "E", "F"};
  std::vector<std::string> methods{"unilateral", "bilateral", "shared"};
  int reps = 3;
  uint64_t seed = 1;
  double time_limit_s = 60.0;
  std::map<std::string, std::string> vars;  // deployment variables of every trial (sa study --set)
};

struct PlannedTrial {
  TrialSpec spec;
  int rep = 0;
  int order = 0;  // position in the participant's randomized sequence
  std::string key() const;  // unique: level/participant/task/method/rep
};

// Participants are numbered per level from 0. Each participant's trials are shuffled
// with a seed derived from (study seed, level, participant).
std::vector<PlannedTrial> plan_study(const StudyConfig& c);

// "novice:11,intermediate:10,expert:8" -> pairs (counts 0..1000, each level once, at least
// one participant); throws ConfigError.
std::vector<std::pair<std::string, int>> parse_participants(const std::string& text);
std::vector<std::string> split_list(const std::string& text);
// "" for a known method (unilateral, bilateral, shared), else why not, naming the known ones.
std::string check_method(const std::string& method);

// Deterministic per-trial seed.
uint64_t trial_seed(uint64_t study_seed, const std::string& level, uint32_t participant, const std::string& task,
                    const std::string& method, int rep);

}  // namespace sa::study
