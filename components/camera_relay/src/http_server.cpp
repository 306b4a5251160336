#include "sa/camera_relay/http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "sa/common/error.hpp"
#include "sa/common/time.hpp"

namespace sa::camera_relay {
namespace {

std::string_view reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return "Status";
  }
}

// A short answer straight from the accepting thread (non-blocking: what does not fit in the
// socket buffer is dropped, the connection is closed anyway).
void answer_and_close(int fd, int status) noexcept {
  char msg[160];
  const int n = std::snprintf(msg, sizeof(msg), "HTTP/1.1 %d %.*s\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
                              status, static_cast<int>(reason(status).size()), reason(status).data());
  (void)!::send(fd, msg, static_cast<size_t>(n), MSG_NOSIGNAL | MSG_DONTWAIT);
  ::close(fd);
}

}  // namespace

ParsedRequest parse_request_head(std::string_view head) {
  ParsedRequest out;
  const size_t eol = head.find("\r\n");
  const std::string_view line = head.substr(0, eol);
  const size_t s1 = line.find(' ');
  const size_t s2 = s1 == std::string_view::npos ? std::string_view::npos : line.find(' ', s1 + 1);
  if (eol == std::string_view::npos || s1 == 0 || s2 == std::string_view::npos) {
    out.error_status = 400;
    return out;
  }
  out.request.method = line.substr(0, s1);
  const std::string_view target = line.substr(s1 + 1, s2 - s1 - 1);
  const size_t q = target.find('?');
  out.request.path = target.substr(0, q);
  if (q != std::string_view::npos) out.request.query = target.substr(q + 1);
  if (out.request.method != "GET" && out.request.method != "HEAD") out.error_status = 405;
  return out;
}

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

HttpServer::HttpServer(const std::string& bind_address, uint16_t port, Handler handler, HttpLimits limits)
    : address_(bind_address), handler_(std::move(handler)), limits_(limits) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) {
    throw ConfigError("viewer: bind address '" + bind_address + "' is not an IPv4 address");
  }
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listen_fd_ < 0) throw RuntimeError(std::string("viewer: socket() failed: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int e = errno;
    ::close(listen_fd_);
    throw RuntimeError("viewer: cannot bind " + bind_address + ":" + std::to_string(port) + ": " + std::strerror(e) +
                       (e == EADDRINUSE ? " (another viewer running? choose another --port)" : ""));
  }
  if (::listen(listen_fd_, 128) != 0) {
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
  for (auto& p : pending_) ::close(p.fd);
  pending_.clear();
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
  std::vector<pollfd> fds;
  while (!stopping_.load()) {
    fds.clear();
    fds.push_back(pollfd{listen_fd_, POLLIN, 0});
    for (const auto& p : pending_) fds.push_back(pollfd{p.fd, POLLIN, 0});
    const int rc = ::poll(fds.data(), fds.size(), 50);  // wake up regularly for deadlines and stop()
    reap(false);
    const int64_t now = monotonic_now_ns();
    // Heads: read what arrived; close what is done, late, or gone.
    size_t i = 1;
    for (auto it = pending_.begin(); it != pending_.end(); ++i) {
      bool finished = false;
      if (rc > 0 && fds[i].revents != 0) finished = read_head(*it);
      if (!finished && now > it->deadline_ns) {
        answer_and_close(it->fd, 408);
        finished = true;
      }
      it = finished ? pending_.erase(it) : std::next(it);
    }
    if (rc <= 0 || (fds[0].revents & POLLIN) == 0) continue;
    while (!stopping_.load()) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd < 0) break;  // EAGAIN: none left
      // Full: the oldest head-in-progress goes, so that a flood of idle connections cannot
      // keep a new client out.
      if (static_cast<int>(pending_.size()) >= limits_.max_pending) {
        answer_and_close(pending_.front().fd, 408);
        pending_.pop_front();
      }
      const int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      pending_.push_back(Pending{fd, now + s_to_ns(limits_.head_timeout_s), {}});
      // Most clients send the request with the connection: serve them without another poll round.
      if (read_head(pending_.back())) pending_.pop_back();
    }
  }
}

bool HttpServer::read_head(Pending& p) noexcept {
  try {
    char buf[2048];
    while (true) {
      const ssize_t n = ::recv(p.fd, buf, sizeof(buf), 0);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return false;  // more later
      if (n <= 0) {  // closed or reset before the head was complete
        ::close(p.fd);
        return true;
      }
      const size_t scan_from = p.head.size() < 3 ? 0 : p.head.size() - 3;
      p.head.append(buf, static_cast<size_t>(n));
      const size_t end = p.head.find("\r\n\r\n", scan_from);
      if (end == std::string::npos) {
        if (p.head.size() > limits_.max_head_bytes) {
          answer_and_close(p.fd, 431);
          return true;
        }
        continue;
      }
      ParsedRequest parsed = parse_request_head(p.head);
      if (parsed.error_status != 0) {
        answer_and_close(p.fd, parsed.error_status);
      } else {
        dispatch(p.fd, std::move(parsed.request));
      }
      return true;
    }
  } catch (...) {  // allocation failure: drop this connection only
    ::close(p.fd);
    return true;
  }
}

void HttpServer::dispatch(int fd, HttpRequest req) noexcept {
  std::lock_guard lock(mutex_);
  if (static_cast<int>(clients_.size()) >= limits_.max_clients) {
    answer_and_close(fd, 503);
    return;
  }
  // The handler writes with blocking sends; a client that stops reading must not hold its
  // thread forever.
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  timeval tv{2, 0};
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof(tv));
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  try {
    Client& c = clients_.emplace_back();
    c.fd = fd;
    c.thread = std::thread([this, &c, r = std::move(req)] { serve(c, r); });
  } catch (...) {
    if (!clients_.empty() && clients_.back().fd == fd && !clients_.back().thread.joinable()) clients_.pop_back();
    ::close(fd);
  }
}

void HttpServer::serve(Client& c, const HttpRequest& req) noexcept {
  HttpConnection conn(c.fd, stopping_);
  try {
    handler_(req, conn);
  } catch (...) {
    // A handler failure closes this connection only.
  }
  ::shutdown(c.fd, SHUT_RDWR);
  c.done.store(true);
}

}  // namespace sa::camera_relay
