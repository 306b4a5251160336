#pragma once
// Printing decoded samples as YAML, JSON (one object per line) or CSV, whole or as a
// selection of fields, and hex dumps of payloads that have no type.
//
//   sa::cdr::Schema schema(sa::idl::idl_text(), "idl/sa_msgs.idl");
//   const auto& type = schema.get("sa::msg::Wrench");
//   sa::cdr::SampleFormatter f(type, sa::cdr::Format::json, {"header.stamp_ns", "force"});
//   std::cout << f.format(sa::cdr::decode(type, bytes));   // {"header.stamp_ns":12,"force":[1,2,3]}
//
// Numbers: integers in full; float and double with "%.<precision>g" (default 6). Arrays and
// sequences of scalars are printed on one line ("[0.1, 0.2, 0.3]"). Enums print their
// enumerator name (the number if the value is not an enumerator). JSON has no NaN/Inf:
// they print as null; YAML uses .nan/.inf.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sa/cdr/types.hpp"
#include "sa/cdr/value.hpp"

namespace sa::cdr {

enum class Format { yaml, json, csv };

struct FormatOptions {
  int precision = 6;          // significant digits of float/double
  // Arrays/sequences longer than this print their first `max_elements` elements and a
  // final string element "... N more"; 0 = print everything.
  size_t max_elements = 0;
  // CSV: one column per element of fixed-size arrays ("q[0]", "q[1]", ...). Otherwise an
  // array is one cell holding its JSON text ("[0.1,0.2]"). Sequences are always one cell.
  bool csv_expand_arrays = false;
};

// A whole sample. YAML is a block mapping, each line ending in '\n'; JSON is one line
// without a trailing newline.
std::string to_yaml(const Value& v, const FormatOptions& options = {});
std::string to_json(const Value& v, const FormatOptions& options = {});
// One scalar as text in the given format (YAML/CSV: plain or quoted; JSON: a JSON value).
std::string scalar_text(const Value& v, Format format, const FormatOptions& options = {});

// Formats samples of one type, whole or as selected fields, in one format.
class SampleFormatter {
 public:
  // `fields`: field paths (see FieldPath); empty = the whole sample. Throws sa::ConfigError
  // for a path that does not exist in `type`.
  SampleFormatter(const Type& type, Format format, const std::vector<std::string>& fields = {},
                  const FormatOptions& options = {});

  // CSV: the header line (column names = field paths, '\n'-terminated). Empty otherwise.
  std::string header() const;
  // One sample: YAML block ("field: value" lines for a selection), JSON object line, or CSV
  // row, always '\n'-terminated. YAML samples are not separated here (echo prints "---").
  std::string format(const Value& sample) const;

  const std::vector<std::string>& columns() const noexcept { return columns_; }

 private:
  struct Column {
    FieldPath path;
    const Type* type;
  };
  const Type* type_;
  Format format_;
  FormatOptions options_;
  std::vector<Column> selection_;   // the --field paths
  std::vector<Column> csv_;         // CSV leaf columns
  std::vector<std::string> columns_;
};

// Classic hex dump: "0000  00 01 00 00 2a 00 00 00  ...  |....*...|", 16 bytes a line.
// At most `max_bytes` are shown (0 = all), then a line "... N more bytes".
std::string hex_dump(std::span<const std::byte> data, size_t max_bytes = 0);
// The bytes as one lower-case hex string ("0001000a..."), at most max_bytes (0 = all).
std::string hex_string(std::span<const std::byte> data, size_t max_bytes = 0);

// Quotes a string for JSON (with the surrounding double quotes). Invalid UTF-8 becomes U+FFFD.
std::string json_quote(std::string_view s);
// A CSV cell: quoted (with "" escaping) when it contains a comma, quote or line break.
std::string csv_cell(std::string_view s);

}  // namespace sa::cdr
