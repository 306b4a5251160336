#pragma once
// Parsing YAML text into yaml-cpp nodes with the project's error messages: every error
// carries file:line:column, and documents whose aliases would expand beyond a bound
// ("billion laughs") are refused before any tree is walked.
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

namespace sa {

// Most nodes a document may hold with every alias expanded. yaml-cpp shares an aliased
// node, but every walk over the tree (variable substitution, emitting, validation) visits
// it once per alias: a few hundred bytes of nested aliases would expand to 10^9 nodes.
// Real configuration files hold a few thousand.
inline constexpr uint64_t kMaxYamlExpandedNodes = 100'000;

// Parses YAML text from `file` (a name for messages). Throws ConfigError with
// file:line:column for a syntax error and for aliases that expand to more than
// kMaxYamlExpandedNodes nodes (counted on the parser's event stream, linear in the text).
YAML::Node parse_yaml(const std::string& text, const std::string& file);

// "file:line:column" (1-based), or "file" when the node has no mark.
std::string yaml_position(const YAML::Node& node, const std::string& file);
// "file:line:column: message" of a yaml-cpp exception.
std::string yaml_error(const YAML::Exception& e, const std::string& file);

}  // namespace sa
