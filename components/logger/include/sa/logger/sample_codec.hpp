#pragma once
// Cyclone DDS's own serializer for the registry's types, used to decode recorded CDR
// bytes into the generated C structs (exporter) and to turn recorded bytes back into
// samples that any writer of the same type can send with dds_writecdr (playback).
//
// Cyclone 0.10 does not expose a topic's sertype through its public API, so the codec
// keeps a private, isolated in-process domain (nothing leaves the process) with one
// probe reader/writer pair per type: one zero-initialised sample written and taken back
// with dds_takecdr yields a serdata whose type is the sertype. Decoding then goes through
// ddsi_serdata_from_ser_iov (which validates the bytes against the type: malformed
// input is rejected, never read out of bounds) and ddsi_serdata_to_sample.
#include <cstddef>
#include <map>
#include <memory>
#include <span>

#include <dds/dds.h>

#include "sa/dds/participant.hpp"

struct ddsi_serdata;
struct ddsi_sertype;

namespace sa::logger {

class SampleCodec {
 public:
  // Throws DdsError if the private domain cannot be created.
  SampleCodec();
  ~SampleCodec();
  SampleCodec(const SampleCodec&) = delete;
  SampleCodec& operator=(const SampleCodec&) = delete;

  // Decodes `cdr` (4-byte encapsulation header included) into `sample`, memory of
  // desc->m_size bytes. For types with strings or sequences the caller frees the contents
  // with dds_sample_free(sample, desc, DDS_FREE_CONTENTS) (also after a failure).
  // Returns false if Cyclone rejects the bytes.
  bool decode(const dds_topic_descriptor_t* desc, std::span<const std::byte> cdr, void* sample) noexcept;

  // A serialized sample for dds_writecdr(writer, ...) on any writer of desc's type (the
  // writer converts between domains); the caller passes ownership to dds_writecdr or
  // releases it with ddsi_serdata_unref. nullptr if the bytes are rejected.
  ddsi_serdata* make_serdata(const dds_topic_descriptor_t* desc, std::span<const std::byte> cdr) noexcept;

  // Domain id of the private domain.
  static constexpr uint32_t kDomain = 231;

 private:
  const ddsi_sertype* sertype(const dds_topic_descriptor_t* desc) noexcept;

  std::unique_ptr<dds::Participant> participant_;
  struct Probe {
    dds::Entity topic;
    dds::Entity reader;
    dds::Entity writer;
    ddsi_serdata* held = nullptr;  // keeps the sertype referenced
    const ddsi_sertype* type = nullptr;
  };
  std::map<const dds_topic_descriptor_t*, Probe> probes_;
};

}  // namespace sa::logger
