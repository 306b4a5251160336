#pragma once
// Training-ready episodes from a recording: one HDF5 group per episode with the follower's
// observations, the leader's actions (the follower's setpoint), the shared-autonomy signals
// and the camera images, each stream with its own capture timestamps, plus an index that
// aligns every stream to the 1 kHz control clock. Layout, units and frames:
// docs/dataset_format.md.
//
//   sa::exporter::export_hdf5("runs/x/recording.mcap", "runs/x/episodes.h5");
//
// Samples are decoded with Cyclone DDS's own deserializer (sa::logger::SampleCodec), so
// the exporter reads exactly what the components published.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace sa::exporter {

struct ExportOptions {
  std::vector<uint32_t> episodes;     // episode indexes to export; empty: all
  bool images = true;                 // include camera images when present
  bool whole_if_no_episodes = true;   // no episode index in the file: export everything as episode 0
  int deflate = 0;                    // gzip level 0..9 for the numeric datasets (0: none)
  bool overwrite = true;              // replace an existing HDF5 output (`sa export` needs --force)
};

struct EpisodeExport {
  uint32_t index = 0;
  std::string group;                        // "/episode_0"
  std::map<std::string, uint64_t> samples;  // stream name -> rows written ("joint_state", "images/left", ...)
  uint64_t control_ticks = 0;               // rows of observations/joint_positions
  double duration_s = 0.0;
};

struct ExportReport {
  std::vector<EpisodeExport> episodes;
  uint64_t undecodable = 0;           // samples Cyclone rejected (skipped, counted)
  std::vector<std::string> warnings;  // e.g. no episode index, a stream missing
};

// Writes `h5_path` through a temporary file beside it (".<name>.tmp-XXXXXX", renamed over
// `h5_path` at the end and removed on every failure), so an existing output is either
// replaced whole or left as it was. Throws sa::ConfigError, before writing anything, when
// `h5_path` is the recording itself, a directory, an existing file that is not HDF5, an
// existing HDF5 file without options.overwrite, or in a folder that does not exist, and for
// an episode index that is not in the file; sa::RuntimeError (mcap::Error) for an unreadable
// recording (without a summary: run `sa recording recover` first) or an HDF5 failure.
ExportReport export_hdf5(const std::filesystem::path& mcap_path, const std::filesystem::path& h5_path,
                         const ExportOptions& options = {});

// True when `path` is an HDF5 file (format signature at offset 0, 512, 1024, ...).
bool is_hdf5_file(const std::filesystem::path& path);

// "0,2,5-7" -> {0, 2, 5, 6, 7}. Throws ConfigError.
std::vector<uint32_t> parse_episode_list(const std::string& text);

}  // namespace sa::exporter
