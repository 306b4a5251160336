#pragma once
// `sa bench record`: the logger under the full control-topic load plus camera streams.
//
// Load phase (real time, over DDS between processes): a child process publishes every
// 1 kHz control topic of the registry (their real types, headers filled) at `control_hz`
// and `cameras` image streams (CompressedImage of `image_bytes` incompressible bytes, the
// size of a 640x480 JPEG, plus its frame info) at `camera_fps`, for `duration_s`; this
// process records them with the Recorder (the logger component's code, polled at
// `poll_hz`) on the loopback configuration. Lost samples are counted twice: by the
// recorder itself and independently, published (child's count) minus recorded (read back
// from the file).
//
// Capacity phase (optional): the writer thread alone, fed the same message mix as fast as
// it takes them, gives the sustained ceiling (messages/s, MB/s) with this compression.
#include <cstdint>
#include <string>

#include "sa/mcap/types.hpp"

namespace sa::logger {

struct RecordBenchOptions {
  double duration_s = 10.0;
  double control_hz = 1000.0;
  int cameras = 2;
  double camera_fps = 30.0;
  size_t image_bytes = 60 * 1024;     // a 640x480 JPEG at quality ~80 (40-70 kB)
  double poll_hz = 200.0;             // the logger component's default rate
  mcap::Compression compression = mcap::Compression::zstd;
  int zstd_level = 1;
  double capacity_s = 3.0;            // 0: skip the capacity phase
  uint32_t domain = 0;                // 0: derived from the pid
  std::string dir;                    // where the recording goes ("": a temporary directory)
  bool keep_file = false;
};

struct RecordBenchResult {
  double duration_s = 0.0;
  int control_topics = 0;
  uint64_t published = 0;        // by the child
  uint64_t received = 0;         // taken by the recorder
  uint64_t recorded = 0;         // read back from the file
  uint64_t lost = 0;             // published - recorded (independent count)
  uint64_t lost_recorder = 0;    // the recorder's own count (sequence gaps, DDS sample_lost)
  uint64_t dropped = 0;          // refused by the recorder's queue
  double messages_per_s = 0.0;   // recorded messages / duration
  double mb_per_s = 0.0;         // recorded payload MB / duration
  double file_mb = 0.0;
  double cpu_percent = 0.0;      // recorder process CPU (take loop + writer thread), % of one core
  double peak_queue_mb = 0.0;
  double capacity_messages_per_s = 0.0;
  double capacity_mb_per_s = 0.0;
  std::string compression;
  std::string file;
  std::string error;             // non-empty if the load phase failed
};

RecordBenchResult run_record_bench(const RecordBenchOptions& options);
std::string to_json(const RecordBenchResult& r, const RecordBenchOptions& o);

}  // namespace sa::logger
