// NetnsPair: two namespaces joined by a veth pair, removed on every exit path.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cerrno>

#include "two_host_support.hpp"

namespace {

using namespace sa;
using preflight::NetnsPair;

bool exists(const std::string& ns) {
  struct stat st{};
  return stat(("/run/netns/" + ns).c_str(), &st) == 0;
}

TEST(NetnsPair, JoinsTwoNamespacesAndRemovesThem) {
  SA_REQUIRE_NETNS();
  std::string a, b;
  {
    NetnsPair pair("sat");
    a = pair.name(0);
    b = pair.name(1);
    EXPECT_TRUE(exists(a));
    EXPECT_TRUE(exists(b));
    // A UDP datagram from "host" a reaches "host" b across the veth pair (sockets keep
    // the namespace they were made in).
    int rx = -1, tx = -1;
    {
      two_host_test::NetnsEnter in_b(b);
      ASSERT_TRUE(in_b.ok());
      rx = socket(AF_INET, SOCK_DGRAM, 0);
      sockaddr_in at{};
      at.sin_family = AF_INET;
      at.sin_port = htons(47123);
      inet_pton(AF_INET, "198.18.0.2", &at.sin_addr);
      ASSERT_EQ(bind(rx, reinterpret_cast<sockaddr*>(&at), sizeof(at)), 0);
      timeval tv{2, 0};
      setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    }
    {
      two_host_test::NetnsEnter in_a(a);
      ASSERT_TRUE(in_a.ok());
      tx = socket(AF_INET, SOCK_DGRAM, 0);
      sockaddr_in to{};
      to.sin_family = AF_INET;
      to.sin_port = htons(47123);
      inet_pton(AF_INET, "198.18.0.2", &to.sin_addr);
      ASSERT_EQ(sendto(tx, "hello", 5, 0, reinterpret_cast<sockaddr*>(&to), sizeof(to)), 5);
    }
    char buf[16] = {};
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    EXPECT_EQ(recvfrom(rx, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len), 5);
    EXPECT_STREQ(buf, "hello");
    char who[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &from.sin_addr, who, sizeof(who));
    EXPECT_STREQ(who, "198.18.0.1");
    close(rx);
    close(tx);
    const auto ifs = test::run_command(pair.exec_prefix(1) + "ip -4 -o addr show dev veth0", 10);
    EXPECT_NE(ifs.output.find("198.18.0.2/24"), std::string::npos) << ifs.output;
  }
  EXPECT_FALSE(exists(a));
  EXPECT_FALSE(exists(b));
}

TEST(NetnsPair, SigtermDuringATestStillRemovesTheNamespaces) {
  SA_REQUIRE_NETNS();
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    NetnsPair pair("sat");
    const std::string names = pair.name(0) + " " + pair.name(1) + "\n";
    (void)!write(fds[1], names.data(), names.size());
    close(fds[1]);
    raise(SIGTERM);  // the handler deletes the namespaces, then the default action ends us
    pause();
    _exit(0);
  }
  close(fds[1]);
  char buf[256] = {};
  const ssize_t n = read(fds[0], buf, sizeof(buf) - 1);
  close(fds[0]);
  int st = 0;
  waitpid(child, &st, 0);
  ASSERT_GT(n, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM);
  std::string a(buf), b;
  b = a.substr(a.find(' ') + 1);
  a = a.substr(0, a.find(' '));
  b.pop_back();
  EXPECT_FALSE(exists(a)) << a;
  EXPECT_FALSE(exists(b)) << b;
}

TEST(NetnsPair, RemovesNamespacesLeftByAProcessThatIsGone) {
  SA_REQUIRE_NETNS();
  // A SIGKILLed test leaves its namespaces; the next one removes them by the pid in the name.
  pid_t dead = 4190000;
  while (kill(dead, 0) == 0 || errno != ESRCH) --dead;
  const std::string name = "sat-" + std::to_string(dead) + "-0-a";
  ASSERT_EQ(test::run_command("ip netns add " + name, 10).exit_code, 0);
  ASSERT_TRUE(exists(name));
  EXPECT_GE(NetnsPair::remove_stale("sat"), 1);
  EXPECT_FALSE(exists(name));
}

}  // namespace
