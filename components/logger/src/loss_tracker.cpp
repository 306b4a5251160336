#include "sa/logger/loss_tracker.hpp"

#include <algorithm>

#include "sa/common/key_values.hpp"

namespace sa::logger {

uint64_t SequenceTracker::observe(uint64_t writer, std::string_view source, uint64_t seq) noexcept {
  WriterState* w = nullptr;
  for (auto& s : writers_) {
    if (s.handle == writer) {
      w = &s;
      break;
    }
  }
  if (w == nullptr) {
    try {
      writers_.emplace_back();
    } catch (...) {
      return 0;  // out of memory: stop tracking this writer rather than fail the take
    }
    w = &writers_.back();
    w->handle = writer;
    w->last = seq;
    copy_string(w->source, source);
    return 0;
  }
  if (seq <= w->last) {
    ++out_of_order_;
    w->last = seq;
    return 0;
  }
  const uint64_t gap = seq - w->last - 1;
  w->last = seq;
  w->lost += gap;
  lost_ += gap;
  return gap;
}

std::string SequenceTracker::worst_source() const {
  const WriterState* worst = nullptr;
  for (const auto& w : writers_) {
    if (w.lost > 0 && (worst == nullptr || w.lost > worst->lost)) worst = &w;
  }
  return worst ? std::string(worst->source) : std::string();
}

void ImageLossTracker::on_image(int64_t stamp) noexcept {
  // Images arrive in capture order: infos older than this image will never be matched.
  // Before the first image, older infos predate the baseline (the image reader may have
  // matched the camera a little later than the info reader).
  while (!pending_.empty() && pending_.front() < stamp) {
    pending_.pop_front();
    if (have_image_) ++lost_;
  }
  have_image_ = true;
  if (!pending_.empty() && pending_.front() == stamp) {
    pending_.pop_front();
    ++matched_;
    return;
  }
  if (images_.size() >= kWindow) images_.pop_front();
  images_.push_back(stamp);
}

void ImageLossTracker::on_info(int64_t stamp, uint64_t gap) noexcept {
  // Images older than this info whose own info never came: their frames are in `gap`
  // (they arrived, so they are not lost images); before the first info they predate the
  // baseline.
  uint64_t arrived_in_gap = 0;
  while (!images_.empty() && images_.front() < stamp) {
    images_.pop_front();
    ++arrived_in_gap;
  }
  if (have_info_ && gap > arrived_in_gap) lost_ += gap - arrived_in_gap;
  have_info_ = true;
  if (!images_.empty() && images_.front() == stamp) {
    images_.pop_front();
    ++matched_;
    return;
  }
  if (pending_.size() >= kWindow) {
    pending_.pop_front();
    ++lost_;
  }
  pending_.push_back(stamp);
}

void ImageLossTracker::finish() noexcept {
  lost_ += pending_.size();
  pending_.clear();
}

}  // namespace sa::logger
