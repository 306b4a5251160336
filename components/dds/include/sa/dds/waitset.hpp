#pragma once
#include <cstdint>
#include <vector>

#include <dds/dds.h>

#include "sa/dds/participant.hpp"

namespace sa::dds {

// Waits until data is available on any attached reader (or a trigger/timeout).
class WaitSet {
 public:
  explicit WaitSet(Participant& p);
  // Wakes on data available on `reader`.
  void attach_data(dds_entity_t reader);
  // Returns the number of triggered conditions (0 on timeout).
  int wait(int64_t timeout_ns) noexcept;
  // Wakes a wait() from another thread.
  void trigger() noexcept;

 private:
  Entity ws_;
  Entity guard_;
  std::vector<Entity> conditions_;
};

}  // namespace sa::dds
