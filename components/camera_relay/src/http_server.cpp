#include "sa/camera_relay/http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "sa/common/error.hpp"

namespace sa::camera_relay {
namespace {

std::string_view reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 503: return "Service Unavailable";
    default: return "Status";
  }
}

}  // namespace

bool HttpConnection::send(const void* data, size_t size) noexcept {
  const auto* p = static_cast<const char*>(data);
  while (size > 0 && open()) {
    const ssize_t n = ::send(fd_, p, size, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      ok_ = false;  // EPIPE, ECONNRESET, or the send timeout (EAGAIN): the client is gone or stuck
      break;
    }
    p += n;
    size -= static_cast<size_t>(n);
  }
  return size == 0 && ok_;
}

bool HttpConnection::peer_closed() noexcept {
  pollfd p{fd_, POLLRDHUP, 0};
  if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR))) ok_ = false;
  return !ok_;
}

bool HttpConnection::respond(int status, std::string_view content_type, std::string_view body) noexcept {
  char head[256];
  const int n = std::snprintf(head, sizeof(head),
                              "HTTP/1.1 %d %.*s\r\nContent-Type: %.*s\r\nContent-Length: %zu\r\n"
                              "Cache-Control: no-store\r\nConnection: close\r\n\r\n",
                              status, static_cast<int>(reason(status).size()), reason(status).data(),
                              static_cast<int>(content_type.size()), content_type.data(), body.size());
  return send(head, static_cast<size_t>(n)) && send(body);
}

HttpServer::HttpServer(const std::string& bind_address, uint16_t port, Handler handler, int max_clients)
    : address_(bind_address), handler_(std::move(handler)), max_clients_(max_clients) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    throw ConfigError("viewer: bind address '" + bind_address + "' is not an IPv4 address");
  }
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw RuntimeError(std::string("viewer: socket() failed: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw RuntimeError("viewer: cannot bind " + bind_address + ":" + std::to_string(port) + ": " + std::strerror(e) +
                       (e == EADDRINUSE ? " (another viewer running? choose another --port)" : ""));
  }
  if (::listen(listen_fd_, 16) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw RuntimeError(std::string("viewer: listen() failed: ") + std::strerror(e));
  }
  socklen_t len = sizeof(addr);
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  acceptor_ = std::thread([this] { accept_loop(); });
}

HttpServer::~HttpServer() { stop(); }

void HttpServer::stop() noexcept {
  if (stopping_.exchange(true)) {
    if (acceptor_.joinable()) acceptor_.join();
    return;
  }
  if (acceptor_.joinable()) acceptor_.join();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
  {
    std::lock_guard lock(mutex_);
    for (auto& c : clients_) ::shutdown(c.fd, SHUT_RDWR);
  }
  reap(true);
}

void HttpServer::reap(bool all) noexcept {
  std::list<Client> finished;
  {
    std::lock_guard lock(mutex_);
    for (auto it = clients_.begin(); it != clients_.end();) {
      auto next = std::next(it);
      if (all || it->done.load()) finished.splice(finished.end(), clients_, it);
      it = next;
    }
  }
  for (auto& c : finished) {
    if (c.thread.joinable()) c.thread.join();
    ::close(c.fd);
  }
}

void HttpServer::accept_loop() noexcept {
  while (!stopping_.load()) {
    pollfd p{listen_fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, 100);  // wake up regularly to notice stop()
    reap(false);
    if (rc <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    // A client that stops reading must not hold its thread forever.
    timeval tv{2, 0};
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    std::lock_guard lock(mutex_);
    if (static_cast<int>(clients_.size()) >= max_clients_) {
      static constexpr char kBusy[] =
          "HTTP/1.1 503 Service Unavailable\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
      ::send(fd, kBusy, sizeof(kBusy) - 1, MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    try {
      Client& c = clients_.emplace_back();
      c.fd = fd;
      c.thread = std::thread([this, &c] { serve(c); });
    } catch (...) {
      ::close(fd);
    }
  }
}

void HttpServer::serve(Client& c) noexcept {
  HttpConnection conn(c.fd, stopping_);
  try {
    // Read the request head (up to 8 KiB); the body of a GET is ignored.
    std::string head;
    char buf[2048];
    while (head.find("\r\n\r\n") == std::string::npos && head.size() < 8192 && !stopping_.load()) {
      const ssize_t n = ::recv(c.fd, buf, sizeof(buf), 0);
      if (n <= 0) break;
      head.append(buf, static_cast<size_t>(n));
    }
    const size_t eol = head.find("\r\n");
    if (eol == std::string::npos) {
      if (!head.empty()) conn.respond(400, "text/plain", "bad request\n");
    } else {
      const std::string line = head.substr(0, eol);
      const size_t s1 = line.find(' ');
      const size_t s2 = s1 == std::string::npos ? std::string::npos : line.find(' ', s1 + 1);
      if (s2 == std::string::npos) {
        conn.respond(400, "text/plain", "bad request\n");
      } else {
        HttpRequest req;
        req.method = line.substr(0, s1);
        std::string target = line.substr(s1 + 1, s2 - s1 - 1);
        const size_t q = target.find('?');
        req.path = target.substr(0, q);
        if (q != std::string::npos) req.query = target.substr(q + 1);
        if (req.method != "GET" && req.method != "HEAD") {
          conn.respond(405, "text/plain", "only GET\n");
        } else {
          handler_(req, conn);
        }
      }
    }
  } catch (...) {
    // A handler failure closes this connection only.
  }
  ::shutdown(c.fd, SHUT_RDWR);
  c.done.store(true);
}

}  // namespace sa::camera_relay
