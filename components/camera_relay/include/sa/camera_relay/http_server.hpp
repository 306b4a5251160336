#pragma once
// A tiny HTTP/1.1 server for the camera viewer: GET only, no keep-alive. Binds 127.0.0.1
// unless told otherwise, so the live images are not served to the network by accident.
//
// Slow clients cannot lock others out: the accepting thread reads every request head
// itself, non-blocking, with a deadline for the whole head (HttpLimits::head_timeout_s,
// answered 408) and a bound on connections still sending their head (the oldest is
// dropped when a new one arrives); a handler thread (at most max_clients, else 503) is
// started only once a complete head is in. A slowloris client that sends one byte at a
// time therefore holds a socket for at most the head deadline and never a handler slot.
//
// A handler answers one request on its Connection; for a stream (multipart MJPEG) it keeps
// writing until the client goes away or the server stops (Connection::open() false).
#include <atomic>
#include <cstdint>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

namespace sa::camera_relay {

struct HttpRequest {
  std::string method;  // "GET"
  std::string path;    // "/stream/left" (without the query)
  std::string query;   // after '?', undecoded
};

// What the server makes of the bytes of a request head it received (up to the blank line,
// at most 8 KiB, possibly cut short): the request, or the status to answer instead
// (400 malformed request line, 405 a method other than GET and HEAD).
struct ParsedRequest {
  HttpRequest request;
  int error_status = 0;  // 0: serve `request`
};
ParsedRequest parse_request_head(std::string_view head);

class HttpConnection {
 public:
  HttpConnection(int fd, const std::atomic<bool>& stopping) : fd_(fd), stopping_(stopping) {}
  // Sends all bytes; false once the peer has gone away, a send timed out, or the server stops.
  bool send(const void* data, size_t size) noexcept;
  bool send(std::string_view s) noexcept { return send(s.data(), s.size()); }
  // A complete response with Content-Length and Connection: close.
  bool respond(int status, std::string_view content_type, std::string_view body) noexcept;
  bool open() const noexcept { return ok_ && !stopping_.load(std::memory_order_relaxed); }
  // True once the client has closed its side (checked without blocking), so that a stream
  // handler frees its slot at once instead of at its next failing send.
  bool peer_closed() noexcept;

 private:
  int fd_;
  const std::atomic<bool>& stopping_;
  bool ok_ = true;
};

struct HttpLimits {
  int max_clients = 16;         // handler threads (streams) at once; more get 503
  int max_pending = 256;        // connections still sending their request head
  double head_timeout_s = 5.0;  // from accept to the end of the head; then 408 and close
  size_t max_head_bytes = 8192; // a longer head gets 431
};

class HttpServer {
 public:
  using Handler = std::function<void(const HttpRequest&, HttpConnection&)>;

  // Binds and listens (port 0: an ephemeral port, see port()). Throws RuntimeError with the
  // address and the reason (e.g. "port 8080 is in use").
  HttpServer(const std::string& bind_address, uint16_t port, Handler handler, HttpLimits limits = {});
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  uint16_t port() const { return port_; }
  const std::string& address() const { return address_; }
  // Closes the listening socket and every client connection, joins all threads.
  void stop() noexcept;
  bool stopping() const { return stopping_.load(); }

 private:
  struct Client {
    int fd = -1;
    std::thread thread;
    std::atomic<bool> done{false};
  };
  // A connection whose request head is still coming in (owned by the accepting thread).
  struct Pending {
    int fd = -1;
    int64_t deadline_ns = 0;
    std::string head;
  };
  void accept_loop() noexcept;
  // Reads what `p` has sent; true once it is finished with (dispatched or answered and closed).
  bool read_head(Pending& p) noexcept;
  void dispatch(int fd, HttpRequest req) noexcept;
  void serve(Client& c, const HttpRequest& req) noexcept;
  void reap(bool all) noexcept;

  std::string address_;
  uint16_t port_ = 0;
  Handler handler_;
  HttpLimits limits_;
  int listen_fd_ = -1;
  std::list<Pending> pending_;  // accepting thread only
  std::atomic<bool> stopping_{false};
  std::mutex mutex_;
  std::list<Client> clients_;
  std::thread acceptor_;
};

}  // namespace sa::camera_relay
