// libFuzzer target: the IDL parser (sa::cdr::Schema, used by the inspector and for the
// `omgidl` schemas of recordings) on arbitrary text. Bad IDL throws sa::ConfigError with
// origin:line:col; a schema that parses is usable: every type can be looked up and printed.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sa/cdr/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text = sa::fuzz::as_text(data, size);
  for (const auto ext : {sa::cdr::Extensibility::final, sa::cdr::Extensibility::appendable}) {
    try {
      const sa::cdr::Schema schema(text, "fuzz.idl", ext);
      for (const auto& name : schema.type_names()) {
        const sa::cdr::Type& type = schema.get(name);
        (void)schema.near_names(name.substr(0, name.size() / 2));
        // An all-zero sample of each type exercises the decoder on the parsed tree.
        const std::byte zeros[64] = {std::byte{0}, std::byte{1}};
        try {
          (void)sa::cdr::to_json(sa::cdr::decode(type, zeros, sizeof(zeros), {.allow_trailing = true}));
        } catch (const sa::cdr::DecodeError&) {
        }
      }
    } catch (const sa::ConfigError&) {
    }
  }
  return 0;
}
