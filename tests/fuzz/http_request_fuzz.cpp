// libFuzzer target: the camera viewer's HTTP request parsing (sa::camera_relay::HttpServer
// reads at most 8 KiB of head and hands it to parse_request_head) on arbitrary bytes.
// Besides not crashing: a request it accepts has a GET or HEAD method and a path and query
// taken from its request line, never from beyond it.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "sa/camera_relay/http_server.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view head = sa::fuzz::as_text(data, size < 8192 ? size : 8192);
  const sa::camera_relay::ParsedRequest p = sa::camera_relay::parse_request_head(head);
  if (p.error_status != 0) {
    if (p.error_status != 400 && p.error_status != 405) std::abort();
    return 0;
  }
  const std::string_view line = head.substr(0, head.find("\r\n"));
  const auto& r = p.request;
  if ((r.method != "GET" && r.method != "HEAD") || line.find(r.path) == std::string_view::npos ||
      line.find(r.query) == std::string_view::npos || r.path.find('?') != std::string::npos) {
    std::fprintf(stderr, "accepted '%s' '%s' '%s' from a request line it does not come from\n", r.method.c_str(),
                 r.path.c_str(), r.query.c_str());
    std::abort();
  }
  return 0;
}
