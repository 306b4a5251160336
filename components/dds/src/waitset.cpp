#include "sa/dds/waitset.hpp"

namespace sa::dds {

WaitSet::WaitSet(Participant& p) {
  ws_ = Entity(check(dds_create_waitset(p.handle()), "dds_create_waitset"));
  guard_ = Entity(check(dds_create_guardcondition(p.handle()), "dds_create_guardcondition"));
  check(dds_waitset_attach(ws_.get(), guard_.get(), 0), "dds_waitset_attach(guard)");
}

void WaitSet::attach_data(dds_entity_t reader) {
  const dds_entity_t rc = dds_create_readcondition(reader, DDS_ANY_STATE);
  check(rc, "dds_create_readcondition");
  conditions_.emplace_back(rc);
  check(dds_waitset_attach(ws_.get(), rc, reader), "dds_waitset_attach(reader)");
}

int WaitSet::wait(int64_t timeout_ns) noexcept {
  const dds_return_t n = dds_waitset_wait(ws_.get(), nullptr, 0, timeout_ns);
  bool triggered = false;
  dds_read_guardcondition(guard_.get(), &triggered);
  if (triggered) dds_set_guardcondition(guard_.get(), false);
  return n < 0 ? 0 : n;
}

void WaitSet::trigger() noexcept { dds_set_guardcondition(guard_.get(), true); }

}  // namespace sa::dds
