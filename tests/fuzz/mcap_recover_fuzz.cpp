// libFuzzer target: sa::mcap::recover() on arbitrary bytes. Besides not crashing, what it
// writes must be a valid recording: the output passes Reader::verify() and holds exactly the
// messages the report counts (a recovery that writes a broken file, or miscounts, lies).
#include <cstdint>
#include <cstdlib>
#include <cstdio>

#include "fuzz_support.hpp"
#include "sa/mcap/reader.hpp"
#include "sa/mcap/recover.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto in = sa::fuzz::write_file("damaged.mcap", data, size);
  const auto out = sa::fuzz::scratch_dir() / "recovered.mcap";
  sa::mcap::RecoverReport report;
  try {
    sa::mcap::RecoverOptions options;
    options.chunk_size = 4096;  // several output chunks from small inputs
    report = sa::mcap::recover(in, out, options);
  } catch (const sa::mcap::Error&) {
    return 0;  // not an MCAP file at all
  }
  if (report.valid_end > report.input_size ||
      (!report.data_end_found && report.valid_end + report.truncated_bytes != report.input_size)) {
    std::fprintf(stderr, "recover: valid_end %llu + truncated %llu != input size %llu\n",
                 static_cast<unsigned long long>(report.valid_end),
                 static_cast<unsigned long long>(report.truncated_bytes),
                 static_cast<unsigned long long>(report.input_size));
    std::abort();
  }
  sa::mcap::Reader r(out);  // throws (a crash here) if recover wrote no readable file
  const sa::mcap::VerifyReport v = r.verify();
  if (!v.ok() || !r.has_summary()) {
    std::fprintf(stderr, "recover wrote a file that does not verify: %s %s\n", v.to_string().c_str(),
                 r.summary_problem().c_str());
    std::abort();
  }
  const uint64_t n = r.read_messages({}, [](const sa::mcap::MessageView&) { return true; });
  if (n != report.messages) {
    std::fprintf(stderr, "recover reported %llu messages, the output holds %llu\n",
                 static_cast<unsigned long long>(report.messages), static_cast<unsigned long long>(n));
    std::abort();
  }
  return 0;
}
