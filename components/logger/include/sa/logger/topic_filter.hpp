#pragma once
// Topic selection for recording and playback: glob patterns over slash-separated topic
// names. `*` matches within one level (no '/'), `**` matches any number of levels
// (including none, so "sa/**" matches "sa/event" and "sa/camera/left/image"), `?` one
// character other than '/'. A pattern without wildcards is an exact name.
#include <string>
#include <string_view>
#include <vector>

namespace sa::logger {

bool glob_match(std::string_view pattern, std::string_view name) noexcept;
bool has_wildcards(std::string_view pattern) noexcept;

class TopicFilter {
 public:
  // include empty means everything; exclude wins over include.
  TopicFilter(std::vector<std::string> include = {}, std::vector<std::string> exclude = {});
  bool matches(std::string_view topic) const noexcept;
  const std::vector<std::string>& include() const { return include_; }
  const std::vector<std::string>& exclude() const { return exclude_; }

 private:
  std::vector<std::string> include_;
  std::vector<std::string> exclude_;
};

// "a,b , c" -> {"a", "b", "c"} (CLI lists).
std::vector<std::string> split_list(std::string_view text);

}  // namespace sa::logger
