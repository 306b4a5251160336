#include "sa/cdr/types.hpp"

#include <algorithm>

#include "sa/common/edit_distance.hpp"
#include "sa/common/error.hpp"
#include "store.hpp"

namespace sa::cdr {

size_t Type::primitive_size() const noexcept {
  switch (kind) {
    case Kind::boolean:
    case Kind::octet:
    case Kind::char8:
    case Kind::int8:
    case Kind::uint8: return 1;
    case Kind::int16:
    case Kind::uint16: return 2;
    case Kind::int32:
    case Kind::uint32:
    case Kind::float32:
    case Kind::enumeration: return 4;
    case Kind::int64:
    case Kind::uint64:
    case Kind::float64: return 8;
    default: return 0;
  }
}

const Member* Type::find_member(std::string_view member_name) const noexcept {
  for (const auto& m : members) {
    if (m.name == member_name) return &m;
  }
  return nullptr;
}

std::string_view Type::enumerator_name(int64_t value) const noexcept {
  for (const auto& e : enumerators) {
    if (e.value == value) return e.name;
  }
  return {};
}

std::string_view to_string(Kind k) noexcept {
  switch (k) {
    case Kind::boolean: return "boolean";
    case Kind::octet: return "octet";
    case Kind::char8: return "char";
    case Kind::int8: return "int8";
    case Kind::uint8: return "uint8";
    case Kind::int16: return "int16";
    case Kind::uint16: return "uint16";
    case Kind::int32: return "int32";
    case Kind::uint32: return "uint32";
    case Kind::int64: return "int64";
    case Kind::uint64: return "uint64";
    case Kind::float32: return "float";
    case Kind::float64: return "double";
    case Kind::string: return "string";
    case Kind::enumeration: return "enum";
    case Kind::structure: return "struct";
    case Kind::sequence: return "sequence";
    case Kind::array: return "array";
  }
  return "?";
}

namespace {

std::string_view strip_global(std::string_view name) {
  if (name.substr(0, 2) == "::") name.remove_prefix(2);
  return name;
}

}  // namespace

void check_idl4_identifiers(std::string_view idl, std::string_view origin) {
  Schema::Store scratch;
  parse_idl(scratch, idl, origin, Extensibility::final, true);
}

Schema::Schema() : store_(std::make_unique<Store>()) {}

Schema::Schema(std::string_view idl, std::string_view origin, Extensibility default_extensibility) : Schema() {
  add(idl, origin, default_extensibility);
}

Schema::Schema(Schema&&) noexcept = default;
Schema& Schema::operator=(Schema&&) noexcept = default;
Schema::~Schema() = default;

void Schema::add(std::string_view idl, std::string_view origin, Extensibility default_extensibility) {
  // Parse into a copy of the maps so that a failed parse leaves this schema as it was;
  // the type nodes are append-only and only reachable through the maps.
  Store trial;
  trial.types = std::move(store_->types);
  trial.named = store_->named;
  trial.typedefs = store_->typedefs;
  trial.constants = store_->constants;
  trial.interned = store_->interned;
  trial.defined_at = store_->defined_at;
  const size_t before = trial.types.size();
  try {
    parse_idl(trial, idl, origin, default_extensibility);
  } catch (...) {
    trial.types.resize(before);
    store_->types = std::move(trial.types);
    throw;
  }
  *store_ = std::move(trial);
}

const Type* Schema::find(std::string_view scoped_name) const noexcept {
  const auto it = store_->named.find(strip_global(scoped_name));
  if (it != store_->named.end()) return it->second;
  const auto td = store_->typedefs.find(strip_global(scoped_name));
  return td == store_->typedefs.end() ? nullptr : td->second;
}

const Type& Schema::get(std::string_view scoped_name) const {
  if (const Type* t = find(scoped_name)) return *t;
  std::string msg = "type '" + std::string(scoped_name) + "' is not defined in the IDL";
  const auto near = near_names(scoped_name);
  if (!near.empty()) {
    msg += " (closest: ";
    for (size_t i = 0; i < near.size(); ++i) msg += (i ? ", " : "") + near[i];
    msg += ")";
  }
  throw sa::ConfigError(msg);
}

std::vector<std::string> Schema::type_names() const {
  std::vector<std::string> out;
  for (const auto& [name, t] : store_->named) out.push_back(name);
  return out;  // std::map keeps them sorted
}

std::vector<std::string> Schema::near_names(std::string_view name, size_t max) const {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& [n, t] : store_->named) scored.emplace_back(edit_distance(strip_global(name), n), n);
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < max; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace sa::cdr
