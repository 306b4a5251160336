#include "sa/logger/topic_filter.hpp"

namespace sa::logger {

bool has_wildcards(std::string_view pattern) noexcept {
  return pattern.find_first_of("*?") != std::string_view::npos;
}

bool glob_match(std::string_view p, std::string_view n) noexcept {
  // Recursive descent with memo-free backtracking; topic names are short.
  size_t i = 0, j = 0;
  while (i < p.size()) {
    if (p[i] == '*') {
      const bool deep = i + 1 < p.size() && p[i + 1] == '*';
      size_t next = i + (deep ? 2 : 1);
      if (deep && next < p.size() && p[next] == '/') {
        // "**/" may also match zero levels.
        if (glob_match(p.substr(next + 1), n.substr(j))) return true;
      }
      for (size_t k = j; k <= n.size(); ++k) {
        if (glob_match(p.substr(next), n.substr(k))) return true;
        if (k < n.size() && n[k] == '/' && !deep) break;
      }
      return false;
    }
    if (j >= n.size()) return false;
    if (p[i] == '?') {
      if (n[j] == '/') return false;
    } else if (p[i] != n[j]) {
      return false;
    }
    ++i;
    ++j;
  }
  return j == n.size();
}

TopicFilter::TopicFilter(std::vector<std::string> include, std::vector<std::string> exclude)
    : include_(std::move(include)), exclude_(std::move(exclude)) {}

bool TopicFilter::matches(std::string_view topic) const noexcept {
  for (const auto& e : exclude_) {
    if (glob_match(e, topic)) return false;
  }
  if (include_.empty()) return true;
  for (const auto& i : include_) {
    if (glob_match(i, topic)) return true;
  }
  return false;
}

std::vector<std::string> split_list(std::string_view text) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= text.size()) {
    size_t j = text.find(',', i);
    if (j == std::string_view::npos) j = text.size();
    std::string_view item = text.substr(i, j - i);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (!item.empty()) out.emplace_back(item);
    i = j + 1;
  }
  return out;
}

}  // namespace sa::logger
