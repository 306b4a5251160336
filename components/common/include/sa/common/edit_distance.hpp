#pragma once
// Levenshtein distance (insertions, deletions, substitutions, each 1), for the "did you
// mean" suggestions of topic, type and parameter names.
#include <cstddef>
#include <string_view>

namespace sa {

size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace sa
