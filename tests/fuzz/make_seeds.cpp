// Writes the binary seed corpora with the project's own code. tests/fuzz/mcap/seeds: short
// recordings as the logger makes them (RecordingWriter: omgidl schema, cdr messages of the
// real types, a committed episode, an attachment), in each compression, and one cut short
// as a killed logger leaves it. tests/fuzz/cdr_decode/seeds: samples of a few real types as
// sa::cdr::encode writes them (XCDR1, as Cyclone does), behind the byte that selects the type
// in cdr_decode_fuzz. Run by hand when a format changes:
//   cmake --build build-san --target make_seeds && build-san/tests/fuzz/make_seeds tests/fuzz
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "sa/cdr/cdr.hpp"
#include "sa/cdr/encode.hpp"
#include "sa/idl/idl_text.hpp"
#include "sa/logger/recording_writer.hpp"

namespace fs = std::filesystem;

namespace {

// The part of idl/sa_msgs.idl the seeds use: a recording holds the IDL of its types, and a
// small text keeps the seeds small (the whole file is 16 KB in every chunk).
constexpr const char* kIdl = R"(module sa { module msg {
  @final struct Header { string<31> source; uint64 seq; int64 stamp_ns; };
  @final struct Wrench { Header header; double force[3]; double torque[3]; };
  @final struct JointState { Header header; double q[7]; double dq[7]; double tau_ext[7]; double tdpa_E_in[7]; };
}; };
)";

void record(const fs::path& out, const std::string& idl, sa::mcap::Compression compression, size_t chunk_size,
            int ticks) {
  const sa::cdr::Schema schema(idl, "seed.idl");
  sa::logger::RecordingWriter w;
  w.open({.out = out, .compression = compression, .chunk_size = chunk_size, .schema_text = idl});
  const uint16_t wrench = w.add_stream({"sa/follower/wrench", "sa::msg::Wrench", {}});
  const uint16_t joints = w.add_stream({"sa/follower/joint_state", "sa::msg::JointState", {}});
  w.add_attachment("robot.urdf", "application/xml", "<robot name=\"seed\"/>", 1'000'000);
  const auto put = [&](int k) {
    const int64_t t = 1'000'000'000 + 1'000'000LL * k;
    const std::string header = "{source: follower_sim, seq: " + std::to_string(k + 1) + ", stamp_ns: " + std::to_string(t) + "}";
    const auto f = sa::cdr::encode(schema.get("sa::msg::Wrench"),
                                   YAML::Load("{header: " + header + ", force: [0.5, -1.25, " + std::to_string(k) + "], torque: [0, 0, 0.01]}"));
    w.write_message(wrench, static_cast<uint32_t>(k + 1), t, t, f);
    const auto q = sa::cdr::encode(schema.get("sa::msg::JointState"),
                                   YAML::Load("{header: " + header + ", q: [0, -0.78, 0, -2.35, 0, 1.57, 0.78]}"));
    w.write_message(joints, static_cast<uint32_t>(k + 1), t, t, q);
  };
  for (int k = 0; k < ticks / 4; ++k) put(k);
  w.begin_episode({{"task", "C"}, {"method", "shared"}, {"operator", "model"}});
  for (int k = ticks / 4; k < ticks; ++k) put(k);
  w.commit_episode({{"outcome", "success"}, {"health", "ok"}});
  w.close({{"received", std::to_string(2 * ticks)}, {"lost", "0"}});
}

void cdr_seeds(const fs::path& dir) {
  fs::create_directories(dir);
  const sa::cdr::Schema schema(sa::idl::idl_text(), "idl/sa_msgs.idl");
  const auto names = schema.type_names();  // cdr_decode_fuzz's order
  const std::pair<const char*, const char*> samples[] = {
      {"sa::msg::Wrench", "{header: {source: follower_sim, seq: 7, stamp_ns: 1000000}, force: [1, 2, 3]}"},
      {"sa::msg::JointState", "{header: {source: leader, seq: 1, stamp_ns: 5}, q: [0, -0.78, 0, -2.35, 0, 1.57, 0.78]}"},
      {"foxglove::CompressedImage", "{frame_id: left, format: jpeg, data: [255, 216, 255, 217]}"},
      {"sa::msg::Command", "{target: logger, verb: episode, args: start task=C, request_id: 3}"},
  };
  for (const auto& [type, fields] : samples) {
    const auto bytes = sa::cdr::encode(schema.get(type), YAML::Load(fields));
    const auto index = static_cast<char>(std::find(names.begin(), names.end(), type) - names.begin());
    std::string file_name = type;
    std::replace(file_name.begin(), file_name.end(), ':', '_');
    std::ofstream out(dir / (file_name + ".cdr"), std::ios::binary);
    out.put(index);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s tests/fuzz\n", argv[0]);
    return 2;
  }
  cdr_seeds(fs::path(argv[1]) / "cdr_decode/seeds");
  const fs::path dir = fs::path(argv[1]) / "mcap/seeds";
  fs::create_directories(dir);
  record(dir / "episode_zstd.mcap", kIdl, sa::mcap::Compression::zstd, 2048, 24);
  record(dir / "episode_lz4.mcap", kIdl, sa::mcap::Compression::lz4, 2048, 24);
  record(dir / "episode_none.mcap", kIdl, sa::mcap::Compression::none, 1024, 8);
  // A logger killed mid-chunk: the zstd recording cut in its last chunk, without summary.
  const auto whole = fs::file_size(dir / "episode_zstd.mcap");
  fs::copy_file(dir / "episode_zstd.mcap", dir / "killed_zstd.mcap", fs::copy_options::overwrite_existing);
  fs::resize_file(dir / "killed_zstd.mcap", whole * 2 / 3);
  for (const auto& e : fs::directory_iterator(dir)) std::printf("%s %ju bytes\n", e.path().c_str(), fs::file_size(e.path()));
  return 0;
}
