#pragma once
// Two network namespaces joined by a veth pair: two "hosts" on one machine, for the
// two-host integration tests and `sa bench rtt --netns`. Needs root (CAP_NET_ADMIN)
// and iproute2 (`ip`).
//
//   namespace a: veth0 198.18.0.1/24, lo up      (198.18.0.0/15 is the benchmarking
//   namespace b: veth0 198.18.0.2/24, lo up       range of RFC 2544: never routed)
//
// Both ends are named veth0 inside their namespace, so one Cyclone configuration that
// selects the interface by name fits both sides. Multicast is not enabled on the pair:
// deployments use unicast peers.
//
// Clean-up: the destructor deletes both namespaces (the veth goes with them). A
// SIGINT/SIGTERM/SIGHUP handler and an exit handler delete the namespaces of every
// live NetnsPair in the process too, and remove_stale() deletes those of a previous
// run whose process no longer exists (a SIGKILL cannot be caught).
#include <string>

namespace sa::preflight {

class NetnsPair {
 public:
  // `tag`: 1-4 lower-case letters; namespaces are "<tag>-<pid>-<n>-a|b". Throws
  // RuntimeError (with ip's message) after removing whatever it created.
  explicit NetnsPair(const std::string& tag = "sa");
  ~NetnsPair();
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  // i = 0 (a) or 1 (b).
  const std::string& name(int i) const { return names_[i]; }
  const std::string& address(int i) const { return addresses_[i]; }
  static constexpr const char* kInterface = "veth0";
  // "ip netns exec <name> " (prefix for a shell command).
  std::string exec_prefix(int i) const;
  // Cyclone configuration for processes in either namespace: veth0, multicast off,
  // both addresses as unicast peers, participant index auto.
  std::string dds_xml() const;
  // Deletes both namespaces now (idempotent, noexcept).
  void remove() noexcept;

  // Whether namespaces can be made here; `why` says why not.
  static bool available(std::string* why = nullptr);
  // Deletes "<tag>-<pid>-*" namespaces whose pid is not a live process; returns how many.
  static int remove_stale(const std::string& tag = "sa");

 private:
  std::string names_[2];
  std::string addresses_[2] = {"198.18.0.1", "198.18.0.2"};
  int slot_ = -1;  // index in the process-wide clean-up list
};

}  // namespace sa::preflight
