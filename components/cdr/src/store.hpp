#pragma once
// Storage behind sa::cdr::Schema, shared by the schema and the IDL parser.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sa/cdr/types.hpp"

namespace sa::cdr {

struct Schema::Store {
  std::vector<std::unique_ptr<Type>> types;                   // every node, append-only
  std::map<std::string, const Type*, std::less<>> named;      // structs and enums by scoped name
  std::map<std::string, const Type*, std::less<>> typedefs;   // aliases by scoped name
  std::map<std::string, int64_t, std::less<>> constants;      // integer consts by scoped name
  std::map<std::string, const Type*, std::less<>> interned;   // anonymous types by spelling
  std::map<std::string, std::string, std::less<>> defined_at; // scoped name -> "origin:line"
};

// Parses `text` into `store`. Throws sa::ConfigError "origin:line:col: message". The caller
// rolls back on error. `idl4_identifiers`: also apply the identifier rules of
// check_idl4_identifiers (types.hpp).
void parse_idl(Schema::Store& store, std::string_view text, std::string_view origin,
               Extensibility default_extensibility, bool idl4_identifiers = false);

}  // namespace sa::cdr
