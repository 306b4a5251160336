// libFuzzer target: sa::cdr::decode() of arbitrary bytes as any type of idl/sa_msgs.idl, then
// the printers `sa topic echo` and the exporter use. Input: byte 0 picks the type, the rest
// is the sample with its encapsulation header. Malformed samples throw DecodeError; nothing
// reads out of bounds or allocates more than the input justifies.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sa/cdr/cdr.hpp"
#include "sa/idl/idl_text.hpp"

namespace {

struct Types {
  sa::cdr::Schema schema{sa::idl::idl_text(), "idl/sa_msgs.idl"};
  std::vector<const sa::cdr::Type*> all;
  Types() {
    for (const auto& name : schema.type_names()) all.push_back(schema.find(name));
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Types types;
  if (size < 1) return 0;
  const sa::cdr::Type& type = *types.all[data[0] % types.all.size()];
  const auto sample = std::as_bytes(std::span(data + 1, size - 1));
  for (const bool trailing : {false, true}) {
    try {
      const sa::cdr::Value v = sa::cdr::decode(type, sample, {.allow_trailing = trailing});
      (void)sa::cdr::to_yaml(v);
      (void)sa::cdr::to_json(v, {.precision = 17, .max_elements = 4});
      const sa::cdr::SampleFormatter csv(type, sa::cdr::Format::csv, {}, {.csv_expand_arrays = true});
      (void)(csv.header() + csv.format(v));
    } catch (const sa::cdr::DecodeError&) {
    }
  }
  (void)sa::cdr::hex_dump(sample, 64);
  return 0;
}
