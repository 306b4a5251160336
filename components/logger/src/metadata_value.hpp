#pragma once
// Reading numbers back from MCAP metadata (string key/value maps) written by the recorder.
#include <cstdint>
#include <string>

#include "sa/mcap/types.hpp"

namespace sa::logger {

// The value of `key` as an unsigned integer; 0 when absent or not a number.
inline uint64_t metadata_u64(const mcap::KeyValueMap& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end()) return 0;
  try {
    return std::stoull(it->second);
  } catch (...) {
    return 0;
  }
}

}  // namespace sa::logger
