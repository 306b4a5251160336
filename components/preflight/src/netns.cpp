#include "sa/preflight/netns.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "sa/common/error.hpp"

namespace sa::preflight {
namespace {

// Live namespaces of this process, for the signal and exit handlers. Fixed storage:
// the signal handler may only read plain memory and call async-signal-safe functions.
constexpr int kSlots = 8;
struct Slot {
  volatile sig_atomic_t used = 0;
  char names[2][64] = {};
};
Slot g_slots[kSlots];
std::mutex g_mutex;
struct sigaction g_previous[3];
constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
const char* g_ip = "/usr/sbin/ip";

// fork + execv + waitpid: async-signal-safe, unlike system().
void ip_netns_del(const char* name) noexcept {
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, STDOUT_FILENO);
      dup2(devnull, STDERR_FILENO);
    }
    char* const argv[] = {const_cast<char*>("ip"), const_cast<char*>("netns"), const_cast<char*>("delete"),
                          const_cast<char*>(name), nullptr};
    execv(g_ip, argv);
    _exit(127);
  }
  if (pid > 0) {
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
  }
}

void remove_all() noexcept {
  for (auto& s : g_slots) {
    if (!s.used) continue;
    for (auto& n : s.names) {
      if (n[0] != '\0') ip_netns_del(n);
      n[0] = '\0';
    }
    s.used = 0;
  }
}

void on_signal(int sig) {
  remove_all();
  // Then what the signal would have done.
  for (int i = 0; i < 3; ++i) {
    if (kSignals[i] == sig) sigaction(sig, &g_previous[i], nullptr);
  }
  raise(sig);
}

void install_handlers_once() {
  static bool done = false;
  if (done) return;
  done = true;
  if (access(g_ip, X_OK) != 0) g_ip = "/sbin/ip";
  std::atexit(remove_all);
  for (int i = 0; i < 3; ++i) {
    struct sigaction sa{};
    sigaction(kSignals[i], nullptr, &g_previous[i]);
    // Keep a handler someone else installed (e.g. a launcher's stop handler); the
    // destructor and the exit handler still clean up then.
    if (g_previous[i].sa_handler != SIG_DFL) continue;
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(kSignals[i], &sa, nullptr);
  }
}

// Runs a shell command; returns its exit code and (stdout+stderr) output.
int run(const std::string& cmd, std::string* out = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::string text;
  std::array<char, 512> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) text.append(buf.data(), n);
  const int st = pclose(p);
  if (out) *out = text;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

bool NetnsPair::available(std::string* why) {
  if (geteuid() != 0) {
    if (why) *why = "network namespaces need root (CAP_NET_ADMIN); run as root";
    return false;
  }
  std::string out;
  if (run("ip netns list", &out) != 0) {
    if (why) *why = "`ip netns` does not work here: " + out;
    return false;
  }
  return true;
}

int NetnsPair::remove_stale(const std::string& tag) {
  int removed = 0;
  DIR* dir = opendir("/run/netns");
  if (!dir) return 0;
  std::vector<std::string> stale;
  const std::string prefix = tag + "-";
  while (dirent* e = readdir(dir)) {
    const std::string n = e->d_name;
    if (n.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(n.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM) continue;  // still alive
    stale.push_back(n);
  }
  closedir(dir);
  for (const auto& n : stale) {
    if (run("ip netns delete " + n) == 0) ++removed;
  }
  return removed;
}

NetnsPair::NetnsPair(const std::string& tag) {
  if (tag.empty() || tag.size() > 4 || tag.find_first_not_of("abcdefghijklmnopqrstuvwxyz") != std::string::npos) {
    throw ConfigError("NetnsPair tag '" + tag + "' must be 1-4 lower-case letters");
  }
  std::string why;
  if (!available(&why)) throw RuntimeError(why);
  remove_stale(tag);
  static int counter = 0;
  std::lock_guard lock(g_mutex);
  install_handlers_once();
  for (int i = 0; i < kSlots; ++i) {
    if (!g_slots[i].used) {
      slot_ = i;
      break;
    }
  }
  if (slot_ < 0) throw RuntimeError("NetnsPair: more than 8 pairs at once in one process");
  const int n = counter++;
  const std::string base = tag + "-" + std::to_string(getpid()) + "-" + std::to_string(n);
  names_[0] = base + "-a";
  names_[1] = base + "-b";
  // Root-namespace names of the veth ends (IFNAMSIZ 16) before they move.
  const std::string va = tag + std::to_string(getpid() % 1000000) + "x" + std::to_string(n % 10);
  const std::string vb = tag + std::to_string(getpid() % 1000000) + "y" + std::to_string(n % 10);
  Slot& s = g_slots[slot_];
  std::snprintf(s.names[0], sizeof(s.names[0]), "%s", names_[0].c_str());
  std::snprintf(s.names[1], sizeof(s.names[1]), "%s", names_[1].c_str());
  s.used = 1;

  const std::vector<std::string> steps = {
      "ip netns add " + names_[0],
      "ip netns add " + names_[1],
      "ip link add " + va + " type veth peer name " + vb,
      "ip link set " + va + " netns " + names_[0],
      "ip link set " + vb + " netns " + names_[1],
      "ip -n " + names_[0] + " link set " + va + " name " + kInterface,
      "ip -n " + names_[1] + " link set " + vb + " name " + kInterface,
      "ip -n " + names_[0] + " addr add " + addresses_[0] + "/24 dev " + kInterface,
      "ip -n " + names_[1] + " addr add " + addresses_[1] + "/24 dev " + kInterface,
      "ip -n " + names_[0] + " link set " + kInterface + " up",
      "ip -n " + names_[1] + " link set " + kInterface + " up",
      "ip -n " + names_[0] + " link set lo up",
      "ip -n " + names_[1] + " link set lo up",
  };
  for (const auto& cmd : steps) {
    std::string out;
    if (run(cmd, &out) != 0) {
      // The veth may exist in the root namespace if moving it failed.
      run("ip link delete " + va);
      for (auto& nm : s.names) {
        ip_netns_del(nm);
        nm[0] = '\0';
      }
      s.used = 0;
      throw RuntimeError("NetnsPair: `" + cmd + "` failed: " + out);
    }
  }
}

NetnsPair::~NetnsPair() { remove(); }

std::string NetnsPair::exec_prefix(int i) const { return "ip netns exec " + names_[i] + " "; }

std::string NetnsPair::dds_xml() const {
  return std::string("<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"") + kInterface +
         "\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
         "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers>"
         "<Peer Address=\"" + addresses_[0] + "\"/><Peer Address=\"" + addresses_[1] +
         "\"/></Peers></Discovery></Domain></CycloneDDS>";
}

void NetnsPair::remove() noexcept {
  std::lock_guard lock(g_mutex);
  if (slot_ < 0) return;
  Slot& s = g_slots[slot_];
  for (auto& nm : s.names) {
    if (nm[0] != '\0') ip_netns_del(nm);
    nm[0] = '\0';
  }
  s.used = 0;
  slot_ = -1;
}

}  // namespace sa::preflight
