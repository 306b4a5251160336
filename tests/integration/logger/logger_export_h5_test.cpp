// HDF5 export read back with Python h5py (Debian python3-h5py, /usr/bin/python3): shapes,
// dtypes, attributes and every value, recomputed by check_h5.py from the source's formulas
// and each row's own capture stamp. The check must also fail on a wrong file.
#include "logger_test_util.hpp"
#include "sa/exporter/export_hdf5.hpp"
#include "sa/logger/recording_info.hpp"

#include <nlohmann/json.hpp>

namespace sa::logger_test {
namespace {

std::string deployment(const fs::path& file) {
  return "name: export\nexecutor: lockstep\ndomain: " + std::to_string(test::unique_domain()) +
         "\nprocesses:\n  - name: all\n    components:\n"
         "      - type: logger_test_source\n        rate_hz: 1000\n"
         "        params:\n"
         "          cameras: [left, right]\n          image_bytes: 300\n"
         "          skip: {follower_ee_wrench: 10}\n"
         "          pause: {autonomy_level: [0.5, 0.7]}\n"
         "          events:\n"
         "            - {t: 0.1, kind: trial_start, source: trial_monitor,\n"
         "               detail: \"task=C method=shared operator=expert participant=2 seed=5\"}\n"
         "            - {t: 1.9, kind: trial_end, source: trial_monitor, detail: \"outcome=success t_entire_s=1.8\"}\n"
         "          commands:\n"
         "            - {t: 2.0, args: \"start operator=alice task=D\"}\n"
         "            - {t: 2.5, args: \"stop outcome=failure\"}\n"
         "      - type: logger\n        rate_hz: 1000\n"
         "        params: {out: \"" + file.string() + "\"}\n";
}

class Export : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("logger-h5");
    mcap_ = dir_ / "rec.mcap";
    run_lockstep(deployment(mcap_), 2700);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // The spec check_h5.py verifies against: episode ranges and tags from the deployment
  // above, health as the recording's episode index has it.
  static fs::path write_spec(const std::vector<uint32_t>& which) {
    const auto s = logger::summarize_recording(mcap_);
    auto health = [&](uint32_t i) { return s.episodes.at(i).health; };
    std::string eps;
    for (uint32_t i : which) {
      if (!eps.empty()) eps += ",\n";
      if (i == 0) {
        eps += "{\"index\": 0, \"first_tick\": 100, \"last_tick\": 1900, \"wrench_skip\": 10, \"eta_pause\": [500, 700],"
               " \"cameras\": [\"left\", \"right\"], \"image_bytes\": 300, \"camera_fps\": 30, \"health\": " +
               nlohmann::json(health(0)).dump() +
               ", \"tags\": {\"task\": \"C\", \"method\": \"shared\", \"operator\": \"expert\", \"participant\": \"2\","
               " \"seed\": \"5\", \"outcome\": \"success\", \"source\": \"trial\", \"end_reason\": \"trial_end\"}}";
      } else {
        eps += "{\"index\": 1, \"first_tick\": 2000, \"last_tick\": 2500, \"wrench_skip\": 10, \"eta_pause\": [500, 700],"
               " \"cameras\": [\"left\", \"right\"], \"image_bytes\": 300, \"camera_fps\": 30, \"health\": " +
               nlohmann::json(health(1)).dump() +
               ", \"tags\": {\"task\": \"D\", \"operator\": \"alice\", \"outcome\": \"failure\", \"source\": \"command\"}}";
      }
    }
    const fs::path spec = dir_ / ("spec_" + std::to_string(which.size()) + ".json");
    std::ofstream(spec) << "{\"episodes\": [" << eps << "]}\n";
    return spec;
  }

  static test::CommandResult check(const fs::path& h5, const fs::path& spec) {
    const fs::path script = fs::path(test::source_dir()) / "tests/integration/logger/check_h5.py";
    return test::run_command(python3() + " " + quote(script) + " " + quote(h5) + " " + quote(spec), 120);
  }

  static fs::path dir_, mcap_;
};
fs::path Export::dir_, Export::mcap_;

TEST_F(Export, H5pyReadsEveryEpisodeWithItsOwnStampsAndTags) {
  const fs::path h5 = dir_ / "all.h5";
  const auto rep = exporter::export_hdf5(mcap_, h5);
  ASSERT_EQ(rep.episodes.size(), 2u);
  EXPECT_EQ(rep.undecodable, 0u);
  EXPECT_EQ(rep.episodes[0].control_ticks, 1801u);
  EXPECT_EQ(rep.episodes[0].samples.at("ee_wrench"), 1801u - 180u);  // ticks 100..1900, minus k % 10 == 9
  EXPECT_EQ(rep.episodes[0].samples.at("eta"), 1801u - 200u);
  const auto r = check(h5, write_spec({0, 1}));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"problems\": []"), std::string::npos) << r.output;
  // The eta pause is below the nominal 1 kHz: the exported health says so, as the index does.
  const auto s = logger::summarize_recording(mcap_);
  EXPECT_NE(s.episodes.at(0).health.find("sa/shared/autonomy"), std::string::npos) << s.episodes.at(0).health;
}

TEST_F(Export, SelectedEpisodesOnlyAndUnknownIndexIsAnError) {
  const fs::path h5 = dir_ / "one.h5";
  exporter::ExportOptions o;
  o.episodes = exporter::parse_episode_list("1");
  const auto rep = exporter::export_hdf5(mcap_, h5, o);
  ASSERT_EQ(rep.episodes.size(), 1u);
  EXPECT_EQ(rep.episodes[0].group, "/episode_1");
  const auto r = check(h5, write_spec({1}));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  o.episodes = {7};
  EXPECT_THROW(exporter::export_hdf5(mcap_, dir_ / "none.h5", o), ConfigError);
  EXPECT_EQ(exporter::parse_episode_list("0,2,5-7"), (std::vector<uint32_t>{0, 2, 5, 6, 7}));
  EXPECT_THROW(exporter::parse_episode_list("3-1"), ConfigError);
  EXPECT_THROW(exporter::parse_episode_list("x"), ConfigError);
}

TEST_F(Export, TheCheckFailsOnAWrongFile) {
  const fs::path h5 = dir_ / "wrong.h5";
  exporter::export_hdf5(mcap_, h5);
  // One value off by 1e-6 rad, and a wrong tag.
  const auto edit = test::run_command(
      python3() + " -c \"import h5py; f = h5py.File('" + h5.string() +
          "', 'r+'); f['episode_0/observations/joint_positions'][5, 3] += 1e-6; f['episode_1'].attrs['outcome'] = 'success'\"",
      60);
  ASSERT_EQ(edit.exit_code, 0) << edit.output;
  const auto r = check(h5, write_spec({0, 1}));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("episode_0/observations/joint_positions: max error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("episode_1.attrs[outcome]"), std::string::npos) << r.output;
}

TEST_F(Export, CliExportsThroughTheSameLibrary) {
  const fs::path h5 = dir_ / "cli.h5";
  const auto r = test::run_command(test::sa_bin() + " export " + quote(mcap_) + " --hdf5 " + quote(h5), 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 episodes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("images/left 55 frames"), std::string::npos) << r.output;
  const auto c = check(h5, write_spec({0, 1}));
  EXPECT_EQ(c.exit_code, 0) << c.output;
  const auto bad = test::run_command(test::sa_bin() + " export " + quote(mcap_) + " --hdf5 " + quote(dir_ / "x.h5") +
                                         " --episodes 9",
                                     60);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("episode 9 is not in"), std::string::npos) << bad.output;
}

// Files in `dir` whose name contains ".tmp" (what a failed export could leave behind).
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> t;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp") != std::string::npos) t.push_back(e.path().string());
  }
  return t;
}

std::string sha256(const fs::path& p) {
  const auto r = test::run_command("sha256sum " + quote(p), 30, false);
  return r.output.substr(0, 64);
}

TEST_F(Export, RefusesToDestroyItsInputOrAnyNonHdf5FileAndLeavesNoTemporaryFile) {
  const fs::path box = dir_ / "safe";
  fs::create_directories(box / "folder");
  const fs::path rec = box / "X.mcap";
  fs::copy_file(mcap_, rec);
  const std::string sum = sha256(rec);
  ASSERT_EQ(sum.size(), 64u);
  const std::string sa = test::sa_bin() + " export ";

  // The output is the input (also through another spelling of the path): usage error, untouched.
  for (const fs::path& out : {rec, box / "folder" / ".." / "X.mcap"}) {
    const auto r = test::run_command(sa + quote(rec) + " --hdf5 " + quote(out), 60);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("is the recording being exported"), std::string::npos) << r.output;
    EXPECT_EQ(test::run_command("cmp " + quote(rec) + " " + quote(mcap_), 30).exit_code, 0) << "X.mcap changed";
    EXPECT_EQ(sha256(rec), sum);
  }
  // A directory (`--hdf5 /tmp` used to leave /tmp.tmp behind) and an existing non-HDF5 file.
  {
    const auto r = test::run_command(sa + quote(rec) + " --hdf5 " + quote(box / "folder"), 60);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
    const fs::path notes = box / "notes.txt";
    std::ofstream(notes) << "not a dataset\n";
    const auto n = test::run_command(sa + quote(rec) + " --hdf5 " + quote(notes) + " --force", 60);
    EXPECT_EQ(n.exit_code, 2) << n.output;
    EXPECT_NE(n.output.find(notes.string() + " exists and is not an HDF5 file"), std::string::npos) << n.output;
    EXPECT_EQ(slurp(notes), "not a dataset\n");
  }
  // An existing HDF5 file is replaced only with --force.
  const fs::path h5 = box / "out.h5";
  ASSERT_EQ(test::run_command(sa + quote(rec) + " --hdf5 " + quote(h5) + " --quiet", 120).exit_code, 0);
  EXPECT_TRUE(exporter::is_hdf5_file(h5));
  EXPECT_FALSE(exporter::is_hdf5_file(rec));
  const std::string h5_sum = sha256(h5);
  const auto again = test::run_command(sa + quote(rec) + " --hdf5 " + quote(h5), 60);
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("--force"), std::string::npos) << again.output;
  EXPECT_EQ(sha256(h5), h5_sum);
  EXPECT_EQ(test::run_command(sa + quote(rec) + " --hdf5 " + quote(h5) + " --force --quiet", 120).exit_code, 0);
  // A write that fails half-way (file size limit; SIGXFSZ ignored so write(2) fails with
  // EFBIG): exit 1, the old output intact, no temporary file left.
  const auto cut = test::run_command("trap '' XFSZ; ulimit -f 64; " + sa + quote(rec) + " --hdf5 " + quote(h5) +
                                         " --force",
                                     120);
  EXPECT_EQ(cut.exit_code, 1) << cut.output;
  EXPECT_TRUE(exporter::is_hdf5_file(h5));
  EXPECT_EQ(check(h5, write_spec({0, 1})).exit_code, 0) << "the previous export is still whole";
  EXPECT_EQ(temporaries(box), std::vector<std::string>{});
  EXPECT_EQ(temporaries(box / "folder"), std::vector<std::string>{});
  EXPECT_EQ(sha256(rec), sum);
}

}  // namespace
}  // namespace sa::logger_test
