// NetnsPair: two namespaces joined by a veth pair, removed on every exit path.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cerrno>
#include <fstream>
#include <sstream>

#include "two_host_support.hpp"

namespace {

using namespace sa;
using preflight::NetnsPair;

bool exists(const std::string& ns) {
  struct stat st{};
  return stat(("/run/netns/" + ns).c_str(), &st) == 0;
}

// Sends a UDP datagram from namespace `from` to `to_address` in namespace `to` (sockets keep
// the namespace they were made in); returns the sender address the receiver saw, "" if none.
std::string udp_sender_seen(const std::string& from, const std::string& to, const char* to_address) {
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_port = htons(47123);
  inet_pton(AF_INET, to_address, &at.sin_addr);
  int rx = -1, tx = -1;
  {
    two_host_test::NetnsEnter in_to(to);
    if (!in_to.ok()) return "";
    rx = socket(AF_INET, SOCK_DGRAM, 0);
    if (bind(rx, reinterpret_cast<sockaddr*>(&at), sizeof(at)) != 0) {
      close(rx);
      return "";
    }
    timeval tv{2, 0};
    setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  {
    two_host_test::NetnsEnter in_from(from);
    if (in_from.ok()) {
      tx = socket(AF_INET, SOCK_DGRAM, 0);
      sendto(tx, "hello", 5, 0, reinterpret_cast<sockaddr*>(&at), sizeof(at));
    }
  }
  char buf[16] = {};
  sockaddr_in sender{};
  socklen_t len = sizeof(sender);
  const ssize_t n = recvfrom(rx, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&sender), &len);
  close(rx);
  if (tx >= 0) close(tx);
  if (n != 5 || std::string(buf) != "hello") return "";
  char who[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &sender.sin_addr, who, sizeof(who));
  return who;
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
    // A UDP datagram from "host" a reaches "host" b across the veth pair.
    EXPECT_EQ(udp_sender_seen(a, b, "198.18.0.2"), "198.18.0.1");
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

// The by-hand recipe of docs/two_host.md as written, but for its two `sa launch` lines (what
// they run, two_host_trial_test runs): both ends come up with their addresses, a datagram
// crosses, and its last line removes the namespaces. The veth names stay the doc's own (the
// recipe once named one `vf`, which `ip link set` reads as its SR-IOV keyword); it runs in a
// network namespace of its own so that they never meet this machine's interfaces, and its
// namespace names get this process's pid.
TEST(NetnsRecipe, DocumentedByHandRecipeWorks) {
  SA_REQUIRE_NETNS();
  const std::string doc = test::read_file(test::source_dir() + "/docs/two_host.md");
  const std::string opening = "By hand:\n\n```\n";
  const size_t begin = doc.find(opening);
  ASSERT_NE(begin, std::string::npos) << "docs/two_host.md has no by-hand recipe";
  const size_t body = begin + opening.size();
  std::istringstream lines(doc.substr(body, doc.find("```", body) - body));
  const std::string lh = "lh-" + std::to_string(getpid()), fh = "fh-" + std::to_string(getpid());
  std::string setup, teardown;
  std::vector<std::string> launches;
  for (std::string line; std::getline(lines, line);) {
    line = std::regex_replace(std::regex_replace(line, std::regex("\\blh\\b"), lh), std::regex("\\bfh\\b"), fh);
    if (line.find("./sa launch") != std::string::npos) {
      launches.push_back(line);
    } else if (line.rfind("ip netns del", 0) == 0) {
      teardown += line + "\n";
    } else {
      setup += line + "\n";
    }
  }
  struct Remove {
    std::string names;
    ~Remove() { test::run_command("for n in " + names + "; do ip netns del $n 2>/dev/null; done", 10); }
  } remove{lh + " " + fh};
  const std::string script = test::temp_dir("recipe") + "/setup.sh";
  std::ofstream(script) << setup;
  const auto r = test::run_command("unshare --net sh -e " + script, 30);
  ASSERT_EQ(r.exit_code, 0) << setup << "---\n" << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\\bUP\\b.*198\\.18\\.0\\.1/24"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\\bUP\\b.*198\\.18\\.0\\.2/24"))) << r.output;
  EXPECT_EQ(udp_sender_seen(lh, fh, "198.18.0.2"), "198.18.0.1");
  // The launchers refuse to start unless both hosts pass the same --set values.
  ASSERT_EQ(launches.size(), 2u);
  const std::regex set_arg("--set [^ &]+");
  auto sets = [&](const std::string& l) {
    std::string out;
    for (std::sregex_iterator it(l.begin(), l.end(), set_arg), e; it != e; ++it) out += it->str() + " ";
    return out;
  };
  EXPECT_EQ(sets(launches[0]), sets(launches[1])) << launches[0] << "\n" << launches[1];
  EXPECT_EQ(test::run_command(teardown, 10).exit_code, 0) << teardown;
  EXPECT_FALSE(exists(lh));
  EXPECT_FALSE(exists(fh));
}

}  // namespace
