#pragma once
// "key=value key2=value2" text, the argument format of Command.args and Event.detail.
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace sa {

using KeyValues = std::map<std::string, std::string, std::less<>>;

// Parses space-separated key=value pairs; a bare word becomes key with value "".
KeyValues parse_key_values(std::string_view text);
std::string format_key_values(const KeyValues& kv);

std::optional<double> kv_double(const KeyValues& kv, std::string_view key);

// 64-bit FNV-1a, used to fingerprint parameter sets and deployment files.
uint64_t fnv1a64(std::string_view data, uint64_t seed = 14695981039346656037ull);

// Copies into a fixed-size char array (IDL bounded string), always terminated.
template <size_t N>
void copy_string(char (&dst)[N], std::string_view src) {
  const size_t n = src.size() < N - 1 ? src.size() : N - 1;
  for (size_t i = 0; i < n; ++i) dst[i] = src[i];
  dst[n] = '\0';
}

}  // namespace sa
