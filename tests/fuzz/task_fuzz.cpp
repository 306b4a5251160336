// libFuzzer target: the task loader (sim/tasks/*.yaml, `sa trial --task FILE`) on arbitrary
// text, with the project's materials.yaml beside it, then the geometry a valid task derives
// (profiles, part geometry, the peg tool). A bad file throws sa::ConfigError naming file:line.
#include <cstdint>
#include <filesystem>

#include "fuzz_support.hpp"
#include "sa/task/task.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::filesystem::copy_file(std::filesystem::path(SA_SOURCE_DIR) / "sim/tasks/materials.yaml",
                             sa::fuzz::scratch_dir() / "materials.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = sa::fuzz::write_file("fuzz.yaml", data, size);
  try {
    const sa::task::Task t = sa::task::load_task(path.string());
    (void)t.peg_profile();
    (void)t.bore_profile();
    (void)t.peg_geometry();
    (void)t.hole_geometry();
    (void)t.peg_tool();
  } catch (const sa::ConfigError&) {
  }
  return 0;
}
