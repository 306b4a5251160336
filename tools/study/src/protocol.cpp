#include "sa/study/protocol.hpp"

#include <algorithm>
#include <random>
#include <sstream>

#include "sa/common/error.hpp"
#include "sa/common/key_values.hpp"

namespace sa::study {

std::string PlannedTrial::key() const {
  return spec.level + "/" + std::to_string(spec.participant) + "/" + spec.task + "/" + spec.method + "/" +
         std::to_string(rep);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<std::pair<std::string, int>> parse_participants(const std::string& text) {
  std::vector<std::pair<std::string, int>> out;
  for (const auto& item : split_list(text)) {
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw ConfigError("--participants '" + item + "': expected level:count");
    const std::string level = item.substr(0, colon);
    if (level != "novice" && level != "intermediate" && level != "expert") {
      throw ConfigError("--participants: level '" + level + "' must be novice, intermediate or expert");
    }
    const std::string count = item.substr(colon + 1);
    if (count.empty() || count.size() > 4 || count.find_first_not_of("0123456789") != std::string::npos) {
      throw ConfigError("--participants '" + item + "': count must be a whole number in 0..1000");
    }
    const int n = std::stoi(count);
    if (n > 1000) throw ConfigError("--participants '" + item + "': count must be in 0..1000");
    for (const auto& [l, c] : out) {
      if (l == level) throw ConfigError("--participants: level '" + level + "' is given twice");
    }
    out.emplace_back(level, n);
  }
  int total = 0;
  for (const auto& [l, c] : out) total += c;
  if (total == 0) throw ConfigError("--participants '" + text + "': needs at least one participant");
  return out;
}

std::string check_method(const std::string& method) {
  if (method == "unilateral" || method == "bilateral" || method == "shared") return {};
  return "unknown method '" + method + "' (methods: unilateral, bilateral, shared)";
}

uint64_t trial_seed(uint64_t study_seed, const std::string& level, uint32_t participant, const std::string& task,
                    const std::string& method, int rep) {
  const std::string key = std::to_string(study_seed) + "/" + level + "/" + std::to_string(participant) + "/" + task +
                          "/" + method + "/" + std::to_string(rep);
  return fnv1a64(key) & 0x7fffffffffffull;  // positive, fits the parameter range
}

std::vector<PlannedTrial> plan_study(const StudyConfig& c) {
  if (c.reps < 1) throw ConfigError("--reps must be >= 1");
  if (c.tasks.empty() || c.methods.empty()) throw ConfigError("a study needs at least one task and one method");
  for (const auto& m : c.methods) {
    if (std::string e = check_method(m); !e.empty()) throw ConfigError(e);
  }
  std::vector<PlannedTrial> out;
  for (const auto& [level, count] : c.participants) {
    for (int p = 0; p < count; ++p) {
      std::vector<PlannedTrial> mine;
      for (const auto& task : c.tasks) {
        for (const auto& method : c.methods) {
          for (int rep = 0; rep < c.reps; ++rep) {
            PlannedTrial t;
            t.spec.task = task;
            t.spec.method = method;
            t.spec.level = level;
            t.spec.participant = static_cast<uint32_t>(p);
            t.spec.study_seed = c.seed;
            t.spec.time_limit_s = c.time_limit_s;
            t.spec.extra_vars = c.vars;
            t.spec.seed = trial_seed(c.seed, level, static_cast<uint32_t>(p), task, method, rep);
            t.rep = rep;
            mine.push_back(t);
          }
        }
      }
      std::mt19937_64 rng(fnv1a64(std::to_string(c.seed) + "/order/" + level + "/" + std::to_string(p)));
      std::shuffle(mine.begin(), mine.end(), rng);
      for (size_t i = 0; i < mine.size(); ++i) mine[i].order = static_cast<int>(i);
      out.insert(out.end(), mine.begin(), mine.end());
    }
  }
  return out;
}

}  // namespace sa::study
