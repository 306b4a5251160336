#include "sa/logger/sample_codec.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <cstdlib>
#include <string>

namespace sa::logger {

SampleCodec::SampleCodec() {
  dds::DomainConfig c;
  c.domain_id = kDomain;
  c.isolated = true;
  participant_ = std::make_unique<dds::Participant>(c);
}

SampleCodec::~SampleCodec() {
  for (auto& [desc, p] : probes_) {
    if (p.held != nullptr) ddsi_serdata_unref(p.held);
  }
  probes_.clear();
  participant_.reset();
}

const ddsi_sertype* SampleCodec::sertype(const dds_topic_descriptor_t* desc) noexcept {
  auto it = probes_.find(desc);
  if (it != probes_.end()) return it->second.type;
  Probe& p = probes_[desc];
  std::string name = std::string("sa_codec_probe_") + desc->m_typename;
  for (char& ch : name) {
    if (ch == ':') ch = '_';
  }
  const dds_entity_t t = dds_create_topic(participant_->handle(), desc, name.c_str(), nullptr, nullptr);
  if (t < 0) return nullptr;
  p.topic = dds::Entity(t);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t r = dds_create_reader(participant_->handle(), t, q, nullptr);
  const dds_entity_t w = dds_create_writer(participant_->handle(), t, q, nullptr);
  dds_delete_qos(q);
  if (r < 0 || w < 0) return nullptr;
  p.reader = dds::Entity(r);
  p.writer = dds::Entity(w);
  // A zero sample: empty strings (NULL pointers serialize as ""), empty sequences.
  void* zero = std::calloc(1, desc->m_size);
  if (zero == nullptr) return nullptr;
  const dds_return_t wrc = dds_write(w, zero);
  std::free(zero);
  if (wrc < 0) return nullptr;
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  // Local delivery is synchronous, so the sample is there already.
  if (dds_takecdr(r, &sd, 1, &info, DDS_ANY_STATE) != 1 || sd == nullptr) return nullptr;
  p.held = sd;
  p.type = sd->type;
  return p.type;
}

ddsi_serdata* SampleCodec::make_serdata(const dds_topic_descriptor_t* desc, std::span<const std::byte> cdr) noexcept {
  const ddsi_sertype* type = sertype(desc);
  if (type == nullptr || cdr.size() < 4 || cdr.size() > 0x7FFFFFFF) return nullptr;
  ddsrt_iovec_t iov;
  iov.iov_base = const_cast<std::byte*>(cdr.data());
  iov.iov_len = static_cast<ddsrt_iov_len_t>(cdr.size());
  return ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, cdr.size());
}

bool SampleCodec::decode(const dds_topic_descriptor_t* desc, std::span<const std::byte> cdr, void* sample) noexcept {
  ddsi_serdata* sd = make_serdata(desc, cdr);
  if (sd == nullptr) return false;
  const bool ok = ddsi_serdata_to_sample(sd, sample, nullptr, nullptr);
  ddsi_serdata_unref(sd);
  return ok;
}

}  // namespace sa::logger
