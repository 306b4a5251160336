#include "sa/dds/endpoint.hpp"

namespace sa::dds {

uint64_t reader_deadline_missed(dds_entity_t reader) noexcept {
  dds_requested_deadline_missed_status_t st{};
  return dds_get_requested_deadline_missed_status(reader, &st) < 0 ? 0 : st.total_count;
}

uint64_t reader_samples_lost(dds_entity_t reader) noexcept {
  dds_sample_lost_status_t st{};
  return dds_get_sample_lost_status(reader, &st) < 0 ? 0 : st.total_count;
}

uint64_t reader_samples_rejected(dds_entity_t reader) noexcept {
  dds_sample_rejected_status_t st{};
  return dds_get_sample_rejected_status(reader, &st) < 0 ? 0 : st.total_count;
}

}  // namespace sa::dds
