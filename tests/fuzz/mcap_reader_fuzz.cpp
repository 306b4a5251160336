// libFuzzer target: sa::mcap::Reader on arbitrary bytes. Every entry point a tool uses on a
// recording (open with its summary, verify, indexed and linear reads, attachments,
// metadata) either works or throws sa::mcap::Error; it never reads out of bounds.
#include <cstdint>

#include "fuzz_support.hpp"
#include "sa/mcap/reader.hpp"

namespace {

uint64_t read_all(sa::mcap::Reader& r, sa::mcap::ReadOptions o) {
  uint64_t bytes = 0;
  try {
    r.read_messages(o, [&](const sa::mcap::MessageView& m) {
      for (std::byte b : m.data) bytes += static_cast<uint8_t>(b);  // touch every byte for ASan
      return true;
    });
  } catch (const sa::mcap::Error&) {
  }
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = sa::fuzz::write_file("input.mcap", data, size);
  try {
    sa::mcap::Reader r(path);
    (void)r.verify().to_string();
    sa::mcap::ReadOptions o;
    read_all(r, o);
    o.order = sa::mcap::ReadOrder::log_time;
    read_all(r, o);
    o = {};
    o.use_summary = false;
    o.allow_truncated = true;
    read_all(r, o);
    for (const auto& a : r.attachment_indexes()) {
      try {
        (void)r.read_attachment(a);
      } catch (const sa::mcap::Error&) {
      }
    }
    for (const auto& m : r.metadata_indexes()) {
      try {
        (void)r.read_metadata(m);
      } catch (const sa::mcap::Error&) {
      }
    }
  } catch (const sa::mcap::Error&) {
  }
  return 0;
}
