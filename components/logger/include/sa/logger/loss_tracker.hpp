#pragma once
// Loss detection from what arrives, independent of the transport's own counters.
//
// SequenceTracker: every project sample carries header.seq, a per-writer counter that
// starts at 1 and grows by 1 per sample. Per writer (identified by its DDS publication
// handle, so that two writers with the same source name and a restarted process each get
// their own baseline) a jump from s to s + 1 + g counts g lost samples. The first sample
// of a writer sets its baseline (nothing before it is counted: the logger may have
// started later). A sequence number that does not grow counts as out-of-order.
//
// ImageLossTracker: foxglove::CompressedImage has no header. A camera writes each image
// and then its sa::msg::CameraFrameInfo with the same capture stamp, so images are
// matched to frame infos by stamp: an info whose image never came, and the frames of an
// info sequence gap whose image did not come either, are lost images.
#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace sa::logger {

class SequenceTracker {
 public:
  // Returns the number of samples newly found lost before this one.
  uint64_t observe(uint64_t writer, std::string_view source, uint64_t seq) noexcept;

  uint64_t lost() const noexcept { return lost_; }
  uint64_t out_of_order() const noexcept { return out_of_order_; }
  size_t writers() const noexcept { return writers_.size(); }
  // The source name of the writer that lost the most samples ("" if none lost).
  std::string worst_source() const;

 private:
  struct WriterState {
    uint64_t handle = 0;
    uint64_t last = 0;
    uint64_t lost = 0;
    char source[32] = {};
  };
  std::vector<WriterState> writers_;  // few per topic: linear search
  uint64_t lost_ = 0;
  uint64_t out_of_order_ = 0;
};

class ImageLossTracker {
 public:
  // An image with capture stamp `stamp_ns` arrived.
  void on_image(int64_t stamp_ns) noexcept;
  // A frame info arrived; `gap` = infos lost just before it (from its SequenceTracker).
  void on_info(int64_t stamp_ns, uint64_t gap) noexcept;
  // End of recording: infos still waiting for their image are lost images.
  void finish() noexcept;

  uint64_t lost() const noexcept { return lost_; }
  uint64_t matched() const noexcept { return matched_; }

 private:
  static constexpr size_t kWindow = 256;
  std::deque<int64_t> images_;   // stamps of images not matched to an info yet (ascending)
  std::deque<int64_t> pending_;  // stamps of infos whose image has not come yet (ascending)
  bool have_info_ = false;
  bool have_image_ = false;
  uint64_t lost_ = 0;
  uint64_t matched_ = 0;
};

}  // namespace sa::logger
