#pragma once
// Typed writers and readers over the registry's topics. Construction throws
// DdsError; write/take are noexcept and count failures (they run at 1 kHz).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "sa/common/key_values.hpp"
#include "sa/dds/participant.hpp"

namespace sa::dds {

// Cumulative (total_count) reader statuses by handle; 0 if the handle is invalid.
uint64_t reader_deadline_missed(dds_entity_t reader) noexcept;
uint64_t reader_samples_lost(dds_entity_t reader) noexcept;
uint64_t reader_samples_rejected(dds_entity_t reader) noexcept;

template <class T>
concept HasHeader = requires(T t) { t.header.seq; t.header.stamp_ns; t.header.source; };

template <class T>
class Writer {
 public:
  Writer() = default;
  Writer(Participant& p, const Topic<T>& topic, const QosOptions& options = {}, std::string_view source = {})
      : name_(topic.name) {
    auto qos = make_qos(options.profile.value_or(topic.info->qos), options);
    const dds_entity_t w = dds_create_writer(p.handle(), p.topic(*topic.info, topic.name), qos.get(), nullptr);
    check(w, "dds_create_writer(" + topic.name + ")");
    writer_ = Entity(w);
    copy_string(source_, source);
  }

  // Writes as is.
  bool write(const T& sample) noexcept {
    const dds_return_t rc = dds_write(writer_.get(), &sample);
    if (rc < 0) {
      ++errors_;
      return false;
    }
    return true;
  }

  // Fills the header (source, next sequence number, stamp) and writes.
  bool publish(T& sample, int64_t stamp_ns) noexcept
    requires HasHeader<T>
  {
    for (size_t i = 0; i < sizeof(source_); ++i) sample.header.source[i] = source_[i];
    sample.header.seq = ++seq_;
    sample.header.stamp_ns = stamp_ns;
    return write(sample);
  }

  const std::string& topic_name() const { return name_; }
  uint64_t errors() const { return errors_; }
  uint64_t sequence() const { return seq_; }
  dds_entity_t handle() const { return writer_.get(); }
  explicit operator bool() const { return static_cast<bool>(writer_); }

  uint32_t matched_readers() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_.get(), &st) < 0) return 0;
    return st.current_count;
  }

 private:
  Entity writer_;
  std::string name_;
  char source_[32] = {};
  uint64_t seq_ = 0;
  uint64_t errors_ = 0;
};

template <class T>
class Reader {
 public:
  static constexpr int kBatch = 64;       // loaned samples per take (take_each)
  static constexpr int kPlainBatch = 4;   // own-buffer samples per take (take_latest)

  Reader() = default;
  Reader(Participant& p, const Topic<T>& topic, const QosOptions& options = {}) : name_(topic.name) {
    auto qos = make_qos(options.profile.value_or(topic.info->qos), options);
    const dds_entity_t r = dds_create_reader(p.handle(), p.topic(*topic.info, topic.name), qos.get(), nullptr);
    check(r, "dds_create_reader(" + topic.name + ")");
    reader_ = Entity(r);
    if constexpr (sa::idl::kPlainSample<T>) buffer_ = std::make_unique<T[]>(kPlainBatch);
  }

  // Takes everything available and copies the newest valid sample into `out`.
  // Returns the number of valid samples taken (0: `out` untouched). Plain samples are
  // taken into the reader's own buffer: a loan would make Cyclone zero a whole batch of
  // samples per take and free it again on return (a quarter of a lockstep trial's DDS cost).
  int take_latest(T& out) noexcept
    requires(sa::idl::kPlainSample<T>)
  {
    int valid = 0;
    if (!buffer_) {
      ++errors_;
      return 0;
    }
    for (;;) {
      void* ptrs[kPlainBatch];
      for (int i = 0; i < kPlainBatch; ++i) ptrs[i] = &buffer_[i];
      dds_sample_info_t infos[kPlainBatch];
      const dds_return_t n = dds_take(reader_.get(), ptrs, infos, kPlainBatch, kPlainBatch);
      if (n <= 0) {
        if (n < 0) ++errors_;
        break;
      }
      for (int i = n - 1; i >= 0; --i) {
        if (infos[i].valid_data) {
          out = buffer_[i];  // later batches are newer
          break;
        }
      }
      for (int i = 0; i < n; ++i) valid += infos[i].valid_data ? 1 : 0;
      if (n < kPlainBatch) break;
    }
    taken_ += static_cast<uint64_t>(valid);
    return valid;
  }

  // Calls f(const T&, const dds_sample_info_t&) for every valid sample, oldest first,
  // on loaned memory (valid only during the call). Returns the number delivered.
  template <class F>
  int take_each(F&& f, int max_samples = 1 << 30) noexcept {
    int delivered = 0;
    while (delivered < max_samples) {
      void* ptrs[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader_.get(), ptrs, infos, kBatch, kBatch);
      if (n <= 0) {
        if (n < 0) ++errors_;
        break;
      }
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          f(*static_cast<const T*>(ptrs[i]), infos[i]);
          ++delivered;
        }
      }
      dds_return_loan(reader_.get(), ptrs, n);
      if (n < kBatch) break;
    }
    taken_ += static_cast<uint64_t>(delivered);
    return delivered;
  }

  // Cumulative counts from Cyclone's statuses (cheap; safe to poll at status rate).
  uint64_t deadline_missed() const { return reader_deadline_missed(reader_.get()); }
  uint64_t samples_lost() const { return reader_samples_lost(reader_.get()); }
  uint64_t samples_rejected() const { return reader_samples_rejected(reader_.get()); }
  uint32_t matched_writers() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(reader_.get(), &st) < 0) return 0;
    return st.current_count;
  }
  uint64_t taken() const { return taken_; }
  uint64_t errors() const { return errors_; }
  const std::string& topic_name() const { return name_; }
  dds_entity_t handle() const { return reader_.get(); }
  explicit operator bool() const { return static_cast<bool>(reader_); }

 private:
  Entity reader_;
  std::string name_;
  std::unique_ptr<T[]> buffer_;  // take_latest's samples (plain types only)
  uint64_t taken_ = 0;
  uint64_t errors_ = 0;
};

// Frees the contents of a sample of a type with sequences (not the struct itself).
template <class T>
void free_contents(T& sample, const dds_topic_descriptor_t* desc) noexcept {
  dds_sample_free(&sample, desc, DDS_FREE_CONTENTS);
}

}  // namespace sa::dds
