// The viewer's HTTP server under slow and idle clients (loopback only): slowloris
// connections that send one byte every 1.5 s must not keep a normal client from the
// viewer page, a head that never completes is answered 408 at its deadline, and a flood
// of idle connections cannot crowd out a new one.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/camera_relay/http_server.hpp"

namespace {

using namespace sa::camera_relay;
using Clock = std::chrono::steady_clock;

int connect_to(uint16_t port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Everything the server sends until it closes, or until `timeout_s` passes.
std::string read_all(int fd, double timeout_s) {
  std::string out;
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[65536];
  while (Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    const int left_ms =
        static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count());
    if (poll(&p, 1, std::max(left_ms, 1)) <= 0) continue;
    const ssize_t n = recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

std::string get(uint16_t port, const std::string& path, double timeout_s) {
  const int fd = connect_to(port);
  if (fd < 0) return {};
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  (void)!send(fd, req.data(), req.size(), MSG_NOSIGNAL);
  std::string out = read_all(fd, timeout_s);
  close(fd);
  return out;
}

// The viewer's own page, served the way CameraViewer serves it.
HttpServer::Handler page_handler() {
  return [](const HttpRequest& req, HttpConnection& c) {
    if (req.path == "/") {
      c.respond(200, "text/html; charset=utf-8", CameraViewer::index_html({"left", "right"}));
    } else {
      c.respond(404, "text/plain", "not found\n");
    }
  };
}

TEST(HttpServer, FortySlowlorisClientsDoNotKeepANormalClientFromThePage) {
  HttpServer server("127.0.0.1", 0, page_handler());  // the viewer's limits: 16 handlers, 5 s head deadline
  std::vector<int> slow;
  for (int i = 0; i < 40; ++i) {
    const int fd = connect_to(server.port());
    ASSERT_GE(fd, 0);
    slow.push_back(fd);
  }
  // Three rounds of one byte per connection, 1.5 s apart (3 s in all, inside the deadline);
  // a normal client fetches the page 0.2 s into each round.
  const std::string request = "GET / HTTP/1.1\r\n";
  const auto t0 = Clock::now();
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(1500 * round));
    for (int fd : slow) ASSERT_EQ(send(fd, &request[static_cast<size_t>(round)], 1, MSG_NOSIGNAL), 1);
    std::this_thread::sleep_until(t0 + std::chrono::milliseconds(1500 * round + 200));
    const auto start = Clock::now();
    const std::string r = get(server.port(), "/", 1.0);
    const double took_s = std::chrono::duration<double>(Clock::now() - start).count();
    EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << "round " << round << ": " << r.substr(0, 80);
    EXPECT_NE(r.find("<title>SharedAssembly cameras</title>"), std::string::npos) << "round " << round;
    EXPECT_NE(r.find("</html>"), std::string::npos) << "round " << round << ": page incomplete";
    EXPECT_LT(took_s, 1.0) << "round " << round;
    std::printf("round %d: 40 slowloris connections open, the page in %.1f ms\n", round, 1e3 * took_s);
  }
  // The slow clients are still waiting (not answered, not closed): nothing was refused.
  for (int fd : slow) {
    pollfd p{fd, POLLIN, 0};
    EXPECT_EQ(poll(&p, 1, 0), 0);
    close(fd);
  }
}

TEST(HttpServer, AHeadThatNeverCompletesIsAnswered408AtItsDeadline) {
  HttpLimits limits;
  limits.head_timeout_s = 0.3;
  HttpServer server("127.0.0.1", 0, page_handler(), limits);
  const int fd = connect_to(server.port());
  ASSERT_GE(fd, 0);
  const auto start = Clock::now();
  ASSERT_EQ(send(fd, "GET / HT", 8, MSG_NOSIGNAL), 8);
  const std::string r = read_all(fd, 3.0);  // returns when the server closes
  const double took_s = std::chrono::duration<double>(Clock::now() - start).count();
  close(fd);
  EXPECT_EQ(r.rfind("HTTP/1.1 408 Request Timeout\r\n", 0), 0u) << r;
  EXPECT_GE(took_s, 0.25);
  EXPECT_LT(took_s, 2.0);
}

TEST(HttpServer, IdleConnectionsBeyondThePendingBoundMakeRoomForNewOnes) {
  HttpLimits limits;
  limits.max_pending = 4;
  HttpServer server("127.0.0.1", 0, page_handler(), limits);
  std::vector<int> idle;
  for (int i = 0; i < 8; ++i) idle.push_back(connect_to(server.port()));
  const std::string r = get(server.port(), "/", 2.0);
  EXPECT_EQ(r.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << r.substr(0, 80);
  // The oldest idle connections were let go (408) to make room.
  EXPECT_EQ(read_all(idle.front(), 2.0).rfind("HTTP/1.1 408", 0), 0u);
  for (int fd : idle) close(fd);
}

TEST(HttpServer, AnOversizedHeadIsRefused) {
  HttpServer server("127.0.0.1", 0, page_handler());
  const int fd = connect_to(server.port());
  ASSERT_GE(fd, 0);
  // 9000 bytes: past the 8 KiB bound, and the server reads them all before it answers (no
  // unread data, so its close is a FIN, not a reset that could discard the answer).
  std::string big = "GET / HTTP/1.1\r\nX-Padding: ";
  big += std::string(9000 - big.size(), 'a');
  (void)!send(fd, big.data(), big.size(), MSG_NOSIGNAL);
  const std::string r = read_all(fd, 3.0);
  close(fd);
  EXPECT_EQ(r.rfind("HTTP/1.1 431", 0), 0u) << r.substr(0, 80);
}

TEST(HttpServer, MalformedAndNonGetRequestsGetTheirStatus) {
  HttpServer server("127.0.0.1", 0, page_handler());
  for (const auto& [req, status] : std::vector<std::pair<std::string, std::string>>{
           {"NONSENSE\r\n\r\n", "400"}, {"POST / HTTP/1.1\r\n\r\n", "405"}, {"GET /x HTTP/1.1\r\n\r\n", "404"}}) {
    const int fd = connect_to(server.port());
    ASSERT_GE(fd, 0);
    (void)!send(fd, req.data(), req.size(), MSG_NOSIGNAL);
    const std::string r = read_all(fd, 3.0);
    close(fd);
    EXPECT_EQ(r.rfind("HTTP/1.1 " + status, 0), 0u) << req << " -> " << r.substr(0, 60);
  }
}

}  // namespace
