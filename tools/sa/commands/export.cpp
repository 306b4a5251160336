// sa export FILE.mcap --hdf5 OUT.h5 [--episodes 0,2,5-7] [--force]: training-ready episodes.
// Refuses (exit 2) an output that is the recording, a directory or an existing non-HDF5
// file, and an existing HDF5 file without --force; writes through a temporary file.
#include <cstdio>

#include "sa/exporter/export_hdf5.hpp"
#include "sa/tools/command.hpp"

namespace {

struct Args {
  std::string file, hdf5, episodes;
  bool no_images = false;
  bool force = false;
  int deflate = 0;
  bool quiet = false;
};

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("export", "Export a recording's episodes to HDF5 (docs/dataset_format.md)");
  c->add_option("file", a->file, "Recording (.mcap)")->required()->check(CLI::ExistingFile);
  c->add_option("--hdf5", a->hdf5, "Output HDF5 file")->required();
  c->add_option("--episodes", a->episodes, "Episode indexes, e.g. 0,2,5-7 (default: all)");
  c->add_flag("--force", a->force, "Replace OUT.h5 if it is an existing HDF5 file");
  c->add_flag("--no-images", a->no_images, "Leave camera images out");
  c->add_option("--deflate", a->deflate, "gzip level 0-9 for numeric datasets")->check(CLI::Range(0, 9));
  c->add_flag("--quiet", a->quiet, "Only errors");
  c->callback([a] {
    sa::exporter::ExportOptions o;
    if (!a->episodes.empty()) o.episodes = sa::exporter::parse_episode_list(a->episodes);
    o.images = !a->no_images;
    o.deflate = a->deflate;
    o.overwrite = a->force;
    const auto rep = sa::exporter::export_hdf5(a->file, a->hdf5, o);
    for (const auto& w : rep.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    if (!a->quiet) {
      std::printf("%s: %zu episodes\n", a->hdf5.c_str(), rep.episodes.size());
      for (const auto& e : rep.episodes) {
        std::printf("  %s  %.2f s  %llu control ticks", e.group.c_str(), e.duration_s,
                    static_cast<unsigned long long>(e.control_ticks));
        for (const auto& [k, n] : e.samples) {
          if (k.rfind("images/", 0) == 0) std::printf("  %s %llu frames", k.c_str(), static_cast<unsigned long long>(n));
        }
        std::printf("\n");
      }
    }
    sa::tools::set_exit_code(0);
  });
}

}  // namespace

SA_COMMAND(export, 62, setup);
