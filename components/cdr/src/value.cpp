#include "sa/cdr/value.hpp"

#include <cctype>
#include <cstdint>

#include "sa/common/error.hpp"

namespace sa::cdr {

const Value* Value::member(std::string_view name) const noexcept {
  if (type == nullptr || type->kind != Kind::structure) return nullptr;
  for (size_t i = 0; i < type->members.size() && i < items.size(); ++i) {
    if (type->members[i].name == name) return &items[i];
  }
  return nullptr;
}

namespace {

[[noreturn]] void not_numeric(const Value& v) {
  throw sa::RuntimeError("value of type " + (v.type ? v.type->name : std::string("?")) + " is not a number");
}

}  // namespace

double Value::as_double() const {
  if (const auto* d = std::get_if<double>(&scalar)) return *d;
  if (const auto* i = std::get_if<int64_t>(&scalar)) return static_cast<double>(*i);
  if (const auto* u = std::get_if<uint64_t>(&scalar)) return static_cast<double>(*u);
  if (const auto* b = std::get_if<bool>(&scalar)) return *b ? 1.0 : 0.0;
  not_numeric(*this);
}

int64_t Value::as_int() const {
  if (const auto* i = std::get_if<int64_t>(&scalar)) return *i;
  if (const auto* u = std::get_if<uint64_t>(&scalar)) return static_cast<int64_t>(*u);
  if (const auto* d = std::get_if<double>(&scalar)) return static_cast<int64_t>(*d);
  if (const auto* b = std::get_if<bool>(&scalar)) return *b ? 1 : 0;
  not_numeric(*this);
}

uint64_t Value::as_uint() const {
  if (const auto* u = std::get_if<uint64_t>(&scalar)) return *u;
  if (const auto* i = std::get_if<int64_t>(&scalar)) return static_cast<uint64_t>(*i);
  if (const auto* d = std::get_if<double>(&scalar)) return static_cast<uint64_t>(*d);
  if (const auto* b = std::get_if<bool>(&scalar)) return *b ? 1 : 0;
  not_numeric(*this);
}

bool Value::as_bool() const {
  if (const auto* b = std::get_if<bool>(&scalar)) return *b;
  return as_double() != 0.0;
}

const std::string& Value::as_string() const {
  if (const auto* s = std::get_if<std::string>(&scalar)) return *s;
  throw sa::RuntimeError("value of type " + (type ? type->name : std::string("?")) + " is not a string");
}

FieldPath FieldPath::parse(std::string_view text) {
  FieldPath p;
  p.text_ = std::string(text);
  auto fail = [&](size_t at, const std::string& what) -> void {
    throw sa::ConfigError("field '" + std::string(text) + "' (character " + std::to_string(at + 1) + "): " + what);
  };
  if (text.empty()) fail(0, "empty field path");
  size_t i = 0;
  bool expect_member = true;
  while (i < text.size()) {
    if (expect_member) {
      const size_t start = i;
      while (i < text.size() && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
      if (i == start) fail(i, "expected a member name");
      p.steps_.push_back(Step{std::string(text.substr(start, i - start)), std::nullopt});
      expect_member = false;
    } else if (text[i] == '.') {
      ++i;
      expect_member = true;
      if (i == text.size()) fail(i, "expected a member name after '.'");
    } else if (text[i] == '[') {
      ++i;
      const size_t start = i;
      size_t index = 0;
      while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
        if (index > (SIZE_MAX - 9) / 10) fail(i, "index too large");
        index = index * 10 + static_cast<size_t>(text[i] - '0');
        ++i;
      }
      if (i == start) fail(i, "expected an index (a non-negative integer)");
      if (i == text.size() || text[i] != ']') fail(i, "expected ']'");
      ++i;
      if (p.steps_.back().index) {
        p.steps_.push_back(Step{std::string(), index});
      } else {
        p.steps_.back().index = index;
      }
    } else {
      fail(i, std::string("unexpected '") + text[i] + "'");
    }
  }
  return p;
}

const Type& FieldPath::resolve(const Type& root) const {
  const Type* t = &root;
  std::string so_far;
  for (const auto& step : steps_) {
    if (!step.member.empty()) {
      if (t->kind != Kind::structure) {
        throw sa::ConfigError("field '" + text_ + "': '" + (so_far.empty() ? t->name : so_far) + "' is a " + t->name +
                              ", it has no member '" + step.member + "'");
      }
      const Member* m = t->find_member(step.member);
      if (m == nullptr) {
        std::string names;
        for (const auto& mm : t->members) names += (names.empty() ? "" : ", ") + mm.name;
        throw sa::ConfigError("field '" + text_ + "': " + t->name + " has no member '" + step.member +
                              "' (members: " + names + ")");
      }
      so_far += (so_far.empty() ? "" : ".") + step.member;
      t = m->type;
    }
    if (step.index) {
      if (t->kind != Kind::array && t->kind != Kind::sequence) {
        throw sa::ConfigError("field '" + text_ + "': '" + so_far + "' is a " + t->name + ", not an array");
      }
      if (t->bound != 0 && *step.index >= t->bound) {
        throw sa::ConfigError("field '" + text_ + "': index " + std::to_string(*step.index) + " is out of range for '" +
                              so_far + "' (" + t->name + ")");
      }
      so_far += "[" + std::to_string(*step.index) + "]";
      t = t->element;
    }
  }
  return *t;
}

const Value* FieldPath::select(const Value& v) const noexcept {
  const Value* cur = &v;
  for (const auto& step : steps_) {
    if (!step.member.empty()) {
      cur = cur->member(step.member);
      if (cur == nullptr) return nullptr;
    }
    if (step.index) {
      if (*step.index >= cur->items.size()) return nullptr;
      cur = &cur->items[*step.index];
    }
  }
  return cur;
}

}  // namespace sa::cdr
