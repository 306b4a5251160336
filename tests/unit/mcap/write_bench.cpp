// Write-throughput measurement for sa::mcap::Writer (not a test; run by hand):
//   mcap_write_bench [messages=1000000] [payload_bytes=200] [dir=/tmp]
// Payloads look like a joint-state sample: doubles following slow sinusoids plus
// noise (compressible like real telemetry, unlike random bytes). Prints MB/s of
// payload, messages/s and the compression ratio for each configuration.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "sa/mcap/writer.hpp"

int main(int argc, char** argv) {
  using namespace sa::mcap;
  const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1'000'000;
  const std::size_t size = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 200;
  const std::filesystem::path dir = argc > 3 ? argv[3] : "/tmp";
  const std::size_t kVariants = 4096;
  std::vector<std::vector<std::byte>> payloads(kVariants, std::vector<std::byte>(size));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (std::size_t v = 0; v < kVariants; ++v) {
    for (std::size_t k = 0; k + 8 <= size; k += 8) {
      const double x = std::sin(0.001 * static_cast<double>(v) * (1.0 + static_cast<double>(k))) + noise(rng);
      std::memcpy(payloads[v].data() + k, &x, 8);
    }
  }
  struct Config {
    const char* name;
    Compression c;
    int level;
    bool background;
  };
  const Config configs[] = {
      {"none", Compression::none, 0, false},      {"lz4", Compression::lz4, 0, false},
      {"lz4 +bg", Compression::lz4, 0, true},     {"zstd-1", Compression::zstd, 1, false},
      {"zstd-1 +bg", Compression::zstd, 1, true}, {"zstd-3", Compression::zstd, 3, false},
      {"zstd-3 +bg", Compression::zstd, 3, true},
  };
  std::printf("%zu messages of %zu bytes, chunk 1 MiB, file in %s\n", n, size, dir.c_str());
  std::printf("%-12s %10s %12s %10s %8s\n", "config", "MB/s", "msgs/s", "file MB", "ratio");
  for (const Config& cfg : configs) {
    const auto path = dir / "sa_mcap_bench.mcap";
    WriterOptions o;
    o.compression = cfg.c;
    o.zstd_level = cfg.level == 0 ? 3 : cfg.level;
    o.background_compression = cfg.background;
    const auto t0 = std::chrono::steady_clock::now();
    Writer w;
    w.open(path, o);
    const auto ch = w.add_channel(0, "/bench", "raw");
    for (std::size_t i = 0; i < n; ++i) {
      if (!w.write_message(ch, static_cast<std::uint32_t>(i), 1000 * i, 1000 * i, payloads[i % kVariants])) {
        std::fprintf(stderr, "write failed: %s\n", w.error().c_str());
        return 1;
      }
    }
    w.close();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double file_mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
    const double payload_mb = static_cast<double>(n * size) / 1e6;
    std::printf("%-12s %10.1f %12.0f %10.1f %8.2f\n", cfg.name, payload_mb / s, static_cast<double>(n) / s, file_mb,
                payload_mb / file_mb);
    std::filesystem::remove(path);
  }
  return 0;
}
