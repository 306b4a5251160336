#pragma once
// A decoded sample as a generic tree that mirrors its Type, and field paths into it
// ("header.stamp_ns", "q[3]", "params[0].key", "K[1][2]").
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "sa/cdr/types.hpp"

namespace sa::cdr {

// One node of a decoded sample. Scalars hold exactly one alternative by kind:
//   boolean -> bool; int8..int64, enumeration -> int64_t; octet, uint8..uint64 -> uint64_t;
//   char8 -> std::string of one byte; float32/float64 -> double; string -> std::string.
// Structs hold their members in declaration order in `items`; sequences and arrays hold
// their elements there.
struct Value {
  const Type* type = nullptr;
  std::variant<std::monostate, bool, int64_t, uint64_t, double, std::string> scalar;
  std::vector<Value> items;

  Kind kind() const noexcept { return type->kind; }
  bool is_scalar() const noexcept { return type->is_primitive() || kind() == Kind::string || kind() == Kind::enumeration; }
  size_t size() const noexcept { return items.size(); }
  const Value& operator[](size_t i) const { return items.at(i); }
  // The struct member named `name`, or nullptr (also for non-structs).
  const Value* member(std::string_view name) const noexcept;

  // Numeric views of a scalar (bool -> 0/1, enum -> its value); throw sa::RuntimeError
  // for strings and aggregates.
  double as_double() const;
  int64_t as_int() const;
  uint64_t as_uint() const;
  bool as_bool() const;
  // String and char scalars; throws sa::RuntimeError otherwise.
  const std::string& as_string() const;
};

// A parsed field path. Grammar: step ('.' step)*, step = member ('[' index ']')*;
// an index may also follow another index (multi-dimensional arrays).
class FieldPath {
 public:
  struct Step {
    std::string member;  // empty for a pure index step after another index
    std::optional<size_t> index;
  };

  // Throws sa::ConfigError on a syntax error ("--field 'q[': expected ']'").
  static FieldPath parse(std::string_view text);

  // Checks the path against `root` and returns the type it selects. Throws sa::ConfigError
  // naming the offending step and the valid members or the array length.
  const Type& resolve(const Type& root) const;

  // The selected node, or nullptr when a sequence index is past the sample's length.
  // Precondition: resolve() accepted the path for v's type.
  const Value* select(const Value& v) const noexcept;

  const std::string& text() const noexcept { return text_; }
  const std::vector<Step>& steps() const noexcept { return steps_; }

 private:
  std::string text_;
  std::vector<Step> steps_;
};

}  // namespace sa::cdr
