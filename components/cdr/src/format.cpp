#include "sa/cdr/format.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "sa/common/error.hpp"

namespace sa::cdr {
namespace {

bool is_scalar_type(const Type& t) { return t.is_primitive() || t.kind == Kind::string || t.kind == Kind::enumeration; }

// Arrays/sequences that print on one line: their leaves are scalars.
bool is_flow_type(const Type& t) {
  if (is_scalar_type(t)) return true;
  if (t.kind == Kind::array || t.kind == Kind::sequence) return is_flow_type(*t.element);
  return false;
}

std::string number_text(double d, int precision, Format f) {
  if (std::isnan(d)) return f == Format::json ? "null" : f == Format::yaml ? ".nan" : "nan";
  if (std::isinf(d)) {
    if (f == Format::json) return "null";
    if (f == Format::yaml) return d > 0 ? ".inf" : "-.inf";
    return d > 0 ? "inf" : "-inf";
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", precision, d);
  return buf;
}

bool yaml_plain_ok(std::string_view s) {
  if (s.empty()) return false;
  const unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (!(std::isalpha(c0) || s[0] == '_' || s[0] == '/')) return false;
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || ch == '_' || ch == '.' || ch == '/' || ch == '-')) return false;
  }
  std::string lower(s);
  for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* kw : {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "nan", "inf"}) {
    if (lower == kw) return false;
  }
  return true;
}

// Member names and field paths ("header.stamp_ns", "q[3]") are valid plain keys in block context.
bool yaml_key_plain_ok(std::string_view key) {
  if (key.empty()) return false;
  const unsigned char c0 = static_cast<unsigned char>(key[0]);
  if (!(std::isalnum(c0) || key[0] == '_')) return false;
  return key.find_first_of(":# \t\"'") == std::string_view::npos;
}

std::string truncation_marker(size_t more, Format f) {
  const std::string text = "... " + std::to_string(more) + " more";
  return f == Format::json || f == Format::yaml ? json_quote(text) : text;
}

void scalar_into(const Value& v, Format f, const FormatOptions& o, std::string& out) {
  const Type& t = *v.type;
  switch (t.kind) {
    case Kind::boolean: out += std::get<bool>(v.scalar) ? "true" : "false"; return;
    case Kind::float32:
    case Kind::float64: out += number_text(std::get<double>(v.scalar), o.precision, f); return;
    case Kind::enumeration: {
      const int64_t n = std::get<int64_t>(v.scalar);
      const std::string_view name = t.enumerator_name(n);
      if (name.empty()) out += std::to_string(n);
      else if (f == Format::json) out += json_quote(name);
      else out += name;
      return;
    }
    case Kind::string:
    case Kind::char8: {
      const std::string& s = std::get<std::string>(v.scalar);
      if (f == Format::json || (f == Format::yaml && !yaml_plain_ok(s))) out += json_quote(s);
      else out += s;
      return;
    }
    default:
      if (const auto* i = std::get_if<int64_t>(&v.scalar)) out += std::to_string(*i);
      else if (const auto* u = std::get_if<uint64_t>(&v.scalar)) out += std::to_string(*u);
      return;
  }
}

void json_into(const Value& v, const FormatOptions& o, std::string& out) {
  const Type& t = *v.type;
  if (is_scalar_type(t)) return scalar_into(v, Format::json, o, out);
  if (t.kind == Kind::structure) {
    out += '{';
    for (size_t i = 0; i < v.items.size(); ++i) {
      if (i) out += ',';
      out += json_quote(t.members[i].name);
      out += ':';
      json_into(v.items[i], o, out);
    }
    out += '}';
    return;
  }
  out += '[';
  const size_t n = o.max_elements ? std::min(o.max_elements, v.items.size()) : v.items.size();
  for (size_t i = 0; i < n; ++i) {
    if (i) out += ',';
    json_into(v.items[i], o, out);
  }
  if (n < v.items.size()) out += (n ? "," : "") + truncation_marker(v.items.size() - n, Format::json);
  out += ']';
}

void yaml_flow(const Value& v, const FormatOptions& o, std::string& out) {
  if (is_scalar_type(*v.type)) return scalar_into(v, Format::yaml, o, out);
  out += '[';
  const size_t n = o.max_elements ? std::min(o.max_elements, v.items.size()) : v.items.size();
  for (size_t i = 0; i < n; ++i) {
    if (i) out += ", ";
    yaml_flow(v.items[i], o, out);
  }
  if (n < v.items.size()) out += (n ? ", " : "") + truncation_marker(v.items.size() - n, Format::yaml);
  out += ']';
}

void yaml_members(const Value& v, size_t indent, const FormatOptions& o, std::string& out, bool first_inline);
void yaml_items(const Value& v, size_t indent, const FormatOptions& o, std::string& out);

// "key: value" at `indent`, the value inline when it fits on the line, else nested below.
void yaml_entry(std::string_view key, const Value* v, size_t indent, const FormatOptions& o, std::string& out,
                bool inline_key = false) {
  if (!inline_key) out.append(indent, ' ');
  out += yaml_key_plain_ok(key) ? std::string(key) : json_quote(key);
  out += ':';
  if (v == nullptr) {
    out += " null\n";
    return;
  }
  const Type& t = *v->type;
  if (is_flow_type(t)) {
    out += ' ';
    yaml_flow(*v, o, out);
    out += '\n';
  } else if (t.kind == Kind::structure) {
    if (v->items.empty()) {
      out += " {}\n";
    } else {
      out += '\n';
      yaml_members(*v, indent + 2, o, out, false);
    }
  } else if (v->items.empty()) {
    out += " []\n";
  } else {
    out += '\n';
    yaml_items(*v, indent + 2, o, out);
  }
}

void yaml_members(const Value& v, size_t indent, const FormatOptions& o, std::string& out, bool first_inline) {
  for (size_t i = 0; i < v.items.size(); ++i) {
    yaml_entry(v.type->members[i].name, &v.items[i], indent, o, out, first_inline && i == 0);
  }
}

// A block sequence of non-flow elements (structs, or collections of structs).
void yaml_items(const Value& v, size_t indent, const FormatOptions& o, std::string& out) {
  const size_t n = o.max_elements ? std::min(o.max_elements, v.items.size()) : v.items.size();
  for (size_t i = 0; i < n; ++i) {
    const Value& e = v.items[i];
    out.append(indent, ' ');
    out += "- ";
    if (e.type->kind == Kind::structure) {
      if (e.items.empty()) out += "{}\n";
      else yaml_members(e, indent + 2, o, out, true);
    } else if (e.items.empty()) {
      out += "[]\n";
    } else {
      out.pop_back();
      out += '\n';
      yaml_items(e, indent + 2, o, out);
    }
  }
  if (n < v.items.size()) {
    out.append(indent, ' ');
    out += "- " + truncation_marker(v.items.size() - n, Format::yaml) + "\n";
  }
}

// CSV leaf columns below `t` at `prefix`.
void csv_columns(const Type& t, const std::string& prefix, bool expand, std::vector<std::string>& out) {
  if (t.kind == Kind::structure) {
    for (const auto& m : t.members) csv_columns(*m.type, prefix.empty() ? m.name : prefix + "." + m.name, expand, out);
  } else if (t.kind == Kind::array && expand && !prefix.empty()) {
    for (uint32_t i = 0; i < t.bound; ++i) csv_columns(*t.element, prefix + "[" + std::to_string(i) + "]", expand, out);
  } else {
    out.push_back(prefix);  // empty: the whole sample is one scalar or collection
  }
}

}  // namespace

std::string scalar_text(const Value& v, Format format, const FormatOptions& options) {
  std::string out;
  if (is_scalar_type(*v.type)) {
    scalar_into(v, format, options, out);
  } else {
    json_into(v, options, out);
  }
  return out;
}

std::string to_json(const Value& v, const FormatOptions& options) {
  std::string out;
  json_into(v, options, out);
  return out;
}

std::string to_yaml(const Value& v, const FormatOptions& options) {
  std::string out;
  const Type& t = *v.type;
  if (t.kind == Kind::structure) {
    if (v.items.empty()) return "{}\n";
    yaml_members(v, 0, options, out, false);
  } else if (is_flow_type(t)) {
    yaml_flow(v, options, out);
    out += '\n';
  } else if (v.items.empty()) {
    out += "[]\n";
  } else {
    yaml_items(v, 0, options, out);
  }
  return out;
}

SampleFormatter::SampleFormatter(const Type& type, Format format, const std::vector<std::string>& fields,
                                 const FormatOptions& options)
    : type_(&type), format_(format), options_(options) {
  for (const auto& f : fields) {
    FieldPath p = FieldPath::parse(f);
    const Type& t = p.resolve(type);
    selection_.push_back(Column{std::move(p), &t});
  }
  if (format_ == Format::csv) {
    std::vector<std::string> names;
    if (selection_.empty()) {
      csv_columns(type, "", options_.csv_expand_arrays, names);
    } else {
      for (const auto& c : selection_) csv_columns(*c.type, c.path.text(), options_.csv_expand_arrays, names);
    }
    for (const auto& n : names) {
      if (n.empty()) {
        csv_.push_back(Column{FieldPath(), type_});
        columns_.push_back("value");
      } else {
        FieldPath p = FieldPath::parse(n);
        const Type* t = &p.resolve(type);
        csv_.push_back(Column{std::move(p), t});
        columns_.push_back(n);
      }
    }
  } else {
    for (const auto& c : selection_) columns_.push_back(c.path.text());
  }
}

std::string SampleFormatter::header() const {
  if (format_ != Format::csv) return {};
  std::string out;
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (i) out += ',';
    out += csv_cell(columns_[i]);
  }
  out += '\n';
  return out;
}

std::string SampleFormatter::format(const Value& sample) const {
  std::string out;
  switch (format_) {
    case Format::yaml:
      if (selection_.empty()) return to_yaml(sample, options_);
      for (const auto& c : selection_) yaml_entry(c.path.text(), c.path.select(sample), 0, options_, out);
      return out;
    case Format::json:
      if (selection_.empty()) {
        json_into(sample, options_, out);
      } else {
        out += '{';
        for (size_t i = 0; i < selection_.size(); ++i) {
          if (i) out += ',';
          out += json_quote(selection_[i].path.text());
          out += ':';
          const Value* v = selection_[i].path.select(sample);
          if (v) json_into(*v, options_, out);
          else out += "null";
        }
        out += '}';
      }
      out += '\n';
      return out;
    case Format::csv:
      for (size_t i = 0; i < csv_.size(); ++i) {
        if (i) out += ',';
        const Value* v = csv_[i].path.steps().empty() ? &sample : csv_[i].path.select(sample);
        if (v == nullptr) continue;  // sequence shorter than the index: empty cell
        std::string cell;
        if (is_scalar_type(*v->type)) scalar_into(*v, Format::csv, options_, cell);
        else json_into(*v, options_, cell);
        out += csv_cell(cell);
      }
      out += '\n';
      return out;
  }
  return out;
}

std::string hex_dump(std::span<const std::byte> data, size_t max_bytes) {
  const size_t n = max_bytes ? std::min(max_bytes, data.size()) : data.size();
  std::string out;
  char buf[32];
  for (size_t line = 0; line < n; line += 16) {
    std::snprintf(buf, sizeof(buf), "%04zx  ", line);
    out += buf;
    std::string ascii;
    for (size_t i = 0; i < 16; ++i) {
      if (line + i < n) {
        const unsigned b = std::to_integer<unsigned>(data[line + i]);
        std::snprintf(buf, sizeof(buf), "%02x ", b);
        out += buf;
        ascii += (b >= 0x20 && b < 0x7f) ? static_cast<char>(b) : '.';
      } else {
        out += "   ";
      }
      if (i == 7) out += ' ';
    }
    out += " |" + ascii + "|\n";
  }
  if (n < data.size()) out += "... " + std::to_string(data.size() - n) + " more bytes\n";
  return out;
}

std::string hex_string(std::span<const std::byte> data, size_t max_bytes) {
  const size_t n = max_bytes ? std::min(max_bytes, data.size()) : data.size();
  static const char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    const unsigned b = std::to_integer<unsigned>(data[i]);
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
  }
  return out;
}

// nlohmann's escaper: control characters as \u00XX, valid UTF-8 kept, invalid bytes as U+FFFD.
std::string json_quote(std::string_view s) {
  return nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string csv_cell(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace sa::cdr
