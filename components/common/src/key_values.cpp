#include "sa/common/key_values.hpp"

#include <charconv>
#include <cstdint>
#include <cstdlib>

namespace sa {

KeyValues parse_key_values(std::string_view text) {
  KeyValues out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    if (j > i) {
      std::string_view token = text.substr(i, j - i);
      const size_t eq = token.find('=');
      if (eq == std::string_view::npos) {
        out[std::string(token)] = "";
      } else {
        out[std::string(token.substr(0, eq))] = std::string(token.substr(eq + 1));
      }
    }
    i = j;
  }
  return out;
}

std::string format_key_values(const KeyValues& kv) {
  std::string s;
  for (const auto& [k, v] : kv) {
    if (!s.empty()) s += ' ';
    s += k;
    s += '=';
    s += v;
  }
  return s;
}

std::optional<double> kv_double(const KeyValues& kv, std::string_view key) {
  auto it = kv.find(key);
  if (it == kv.end()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0') return std::nullopt;
  return v;
}

uint64_t fnv1a64(std::string_view data, uint64_t seed) {
  uint64_t h = seed;
  for (unsigned char c : data) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace sa
