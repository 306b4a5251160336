#include "sa/exporter/export_hdf5.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>

#include "h5.hpp"
#include "sa/common/error.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/idl/msgs.hpp"
#include "sa/logger/recording_info.hpp"
#include "sa/logger/sample_codec.hpp"
#include "sa/mcap/reader.hpp"

namespace sa::exporter {
namespace {

namespace fs = std::filesystem;

// One decoded sample of a numeric stream: capture stamp and a fixed number of values.
struct Row {
  int64_t t = 0;
  std::vector<double> v;
};

struct Stream {
  std::vector<Row> rows;
  void add(int64_t t, std::initializer_list<std::span<const double>> parts) {
    Row r;
    r.t = t;
    for (auto p : parts) r.v.insert(r.v.end(), p.begin(), p.end());
    rows.push_back(std::move(r));
  }
  void sort() {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.t < b.t; });
  }
  std::vector<int64_t> stamps() const {
    std::vector<int64_t> t;
    t.reserve(rows.size());
    for (const auto& r : rows) t.push_back(r.t);
    return t;
  }
  // Columns [first, first + n) of every row, row-major.
  std::vector<double> columns(size_t first, size_t n) const {
    std::vector<double> out;
    out.reserve(rows.size() * n);
    for (const auto& r : rows) out.insert(out.end(), r.v.begin() + first, r.v.begin() + first + n);
    return out;
  }
};

struct Image {
  int64_t t = 0;
  std::vector<uint8_t> data;
  std::string format;
};

struct Camera {
  std::vector<Image> frames;
  uint32_t width = 0, height = 0;
};

struct EpisodeData {
  Stream joint_state, ee_pose, ee_wrench, actions, eta, f_ff, contact;
  std::vector<std::string> skill;  // parallel to eta rows before sorting: kept as a row value index
  std::map<std::string, Camera> cameras;
};

std::span<const double> span_of(const double* p, size_t n) { return {p, n}; }

struct Describe {
  const char* units;
  const char* frame;
  const char* description;
};

void describe(hid_t ds, const Describe& d) {
  h5::attr_string(ds, "units", d.units);
  if (d.frame[0] != '\0') h5::attr_string(ds, "frame", d.frame);
  h5::attr_string(ds, "description", d.description);
}

std::vector<int64_t> align(const std::vector<int64_t>& ticks, const std::vector<int64_t>& stamps) {
  // For each control tick: the latest sample at or before its stamp, -1 if none.
  std::vector<int64_t> idx(ticks.size(), -1);
  size_t j = 0;
  for (size_t k = 0; k < ticks.size(); ++k) {
    while (j < stamps.size() && stamps[j] <= ticks[k]) ++j;
    idx[k] = static_cast<int64_t>(j) - 1;
  }
  return idx;
}

const std::set<std::string>& integer_keys() {
  static const std::set<std::string> k = {"index", "start_ns", "end_ns", "opened_ns", "closed_ns", "messages",
                                          "received", "lost", "deadline_misses"};
  return k;
}

void write_episode_attributes(hid_t g, const logger::EpisodeSummary& e, const EpisodeData& d) {
  for (const auto& [key, v] : e.meta) {
    // Tags come from users (`sa record episode start a/b=c`): keep attribute names plain.
    std::string k = key;
    for (char& c : k) {
      if (c == '/') c = '_';
    }
    if (k.empty() || k == "num_control_ticks") continue;
    if (integer_keys().count(k)) {
      try {
        h5::attr_int(g, k, std::stoll(v));
        continue;
      } catch (...) {
      }
    } else if (k == "duration_s" || k == "t_entire_s" || k == "t_first_contact_s") {
      try {
        h5::attr_double(g, k, std::stod(v));
        continue;
      } catch (...) {
      }
    }
    h5::attr_string(g, k, v);
  }
  if (!e.meta.count("index")) h5::attr_int(g, "index", e.index);
  if (!e.meta.count("start_ns")) h5::attr_int(g, "start_ns", static_cast<int64_t>(e.start_ns));
  if (!e.meta.count("end_ns")) h5::attr_int(g, "end_ns", static_cast<int64_t>(e.end_ns));
  if (!e.meta.count("health")) h5::attr_string(g, "health", "unknown (no episode index)");
  h5::attr_int(g, "num_control_ticks", static_cast<int64_t>(d.joint_state.rows.size()));
}

void write_root_attributes(hid_t f, const fs::path& src, const logger::RecordingSummary& sum) {
  h5::attr_string(f, "format", "SharedAssembly episodes");
  h5::attr_string(f, "format_version", "1");
  h5::attr_string(f, "created_by", "sa export (sa::exporter::export_hdf5)");
  h5::attr_string(f, "source_recording", fs::absolute(src).string());
  h5::attr_string(f, "layout", "docs/dataset_format.md");
  std::string clock = "unknown";
  if (sum.recording) {
    auto it = sum.recording->find("clock");
    if (it != sum.recording->end()) clock = it->second;
  }
  h5::attr_string(f, "clock", clock);
  h5::attr_string(f, "time",
                  "timestamps_ns: int64 capture stamps (header.stamp_ns, images: CompressedImage.timestamp) "
                  "on the deployment clock, ns; simulated time when clock = simulated. Every stream keeps its own "
                  "stamps; align/<stream>[k] is the row of <stream> latest at or before control tick k "
                  "(observations/timestamps_ns[k]), -1 if none");
  h5::attr_string(f, "control_rate_hz", "1000");
  h5::attr_string(f, "frames",
                  "O: follower robot base frame (world), z up, m; EE: tool frame at the peg tip; "
                  "ee_position/ee_quaternion_xyzw: pose of EE in O; ee_velocity: (v, w) of EE expressed in O; "
                  "ee_wrench: external wrench on the EE (force, moment) in the EE frame; "
                  "f_ff: skill feed-forward wrench in the EE frame; joints 1..7 of a Panda-class arm");
  h5::attr_string(f, "units",
                  "joint_positions: rad; joint_velocities: rad/s; tau_ext: Nm; ee_position: m; "
                  "ee_quaternion_xyzw: unit quaternion (x, y, z, w); ee_velocity: m/s, rad/s; "
                  "ee_wrench, f_ff: N (0..2), Nm (3..5); eta: 1 (0 operator only .. 1 skill fully on); "
                  "phase: enum (0 free, 1 surface, 2 rim, 3 inserting, 4 jammed, 5 inserted); "
                  "lateral_force, axial_force: N; depth: m; images: encoded bytes (see format); timestamps_ns: ns");
  h5::attr_string(f, "quaternion_convention", "x, y, z, w (Hamilton, unit norm)");
  h5::attr_string(f, "phase_names", "free,surface,rim,inserting,jammed,inserted");
}

// Writes one episode's groups; `align` holds, per stream, the row latest at each control tick.
struct EpisodeWriter {
  EpisodeData& d;
  int deflate;
  EpisodeExport& rep;
  std::vector<int64_t> ticks;  // the control clock: follower joint state stamps
  h5::Id align_g;

  void write_align(const std::string& stream, const std::vector<int64_t>& stamps) {
    describe(h5::write_i64(align_g.get(), stream, align(ticks, stamps), deflate).get(),
             {"index", "", "per control tick: row of this stream latest at or before the tick's stamp, -1 if none"});
  }

  void observations(hid_t obs) {
    const size_t n = d.joint_state.rows.size();
    describe(h5::write_f64(obs, "joint_positions", d.joint_state.columns(0, 7), n, 7, deflate).get(),
             {"rad", "", "follower joint positions q (sa/follower/joint_state)"});
    describe(h5::write_f64(obs, "joint_velocities", d.joint_state.columns(7, 7), n, 7, deflate).get(),
             {"rad/s", "", "follower joint velocities dq"});
    describe(h5::write_f64(obs, "tau_ext", d.joint_state.columns(14, 7), n, 7, deflate).get(),
             {"Nm", "", "estimated external joint torques"});
    describe(h5::write_i64(obs, "timestamps_ns", ticks, deflate).get(),
             {"ns", "", "capture stamps of the follower joint state: the 1 kHz control clock"});
    const size_t np = d.ee_pose.rows.size();
    describe(h5::write_f64(obs, "ee_position", d.ee_pose.columns(0, 3), np, 3, deflate).get(),
             {"m", "O", "EE (peg tip) position in the base frame (sa/follower/ee_pose)"});
    describe(h5::write_f64(obs, "ee_quaternion_xyzw", d.ee_pose.columns(3, 4), np, 4, deflate).get(),
             {"1", "O", "EE orientation in the base frame, quaternion (x, y, z, w)"});
    describe(h5::write_f64(obs, "ee_velocity", d.ee_pose.columns(7, 6), np, 6, deflate).get(),
             {"m/s, rad/s", "O", "EE spatial velocity (v, w) expressed in O"});
    describe(h5::write_i64(obs, "ee_pose_timestamps_ns", d.ee_pose.stamps(), deflate).get(),
             {"ns", "", "capture stamps of ee_position / ee_quaternion_xyzw / ee_velocity"});
    const size_t nw = d.ee_wrench.rows.size();
    describe(h5::write_f64(obs, "ee_wrench", d.ee_wrench.columns(0, 6), nw, 6, deflate).get(),
             {"N, Nm", "EE", "external wrench on the EE (fx, fy, fz, mx, my, mz), EE frame (sa/follower/ee_wrench)"});
    describe(h5::write_i64(obs, "ee_wrench_timestamps_ns", d.ee_wrench.stamps(), deflate).get(),
             {"ns", "", "capture stamps of ee_wrench"});
    rep.samples["joint_state"] = n;
    rep.samples["ee_pose"] = np;
    rep.samples["ee_wrench"] = nw;
  }

  void images(hid_t obs) {
    if (d.cameras.empty()) return;
    h5::Id images = h5::create_group(obs, "images");
    for (auto& [cam, c] : d.cameras) {
      h5::Id cg = h5::create_group(images.get(), cam);
      std::vector<std::vector<uint8_t>> data;
      std::vector<std::string> formats;
      std::vector<int64_t> stamps;
      for (auto& f : c.frames) {
        data.push_back(std::move(f.data));
        formats.push_back(f.format);
        stamps.push_back(f.t);
      }
      describe(h5::write_vlen_u8(cg.get(), "data", data).get(),
               {"bytes", "", "encoded frames (see format: jpeg / png / raw_rgb8), one per row"});
      describe(h5::write_strings(cg.get(), "format", formats).get(), {"", "", "encoding of each frame"});
      describe(h5::write_i64(cg.get(), "timestamps_ns", stamps, deflate).get(),
               {"ns", "", "capture stamps (CompressedImage.timestamp)"});
      h5::attr_string(cg.get(), "format", formats.empty() ? "" : formats.front());
      h5::attr_int(cg.get(), "width", c.width);
      h5::attr_int(cg.get(), "height", c.height);
      h5::attr_string(cg.get(), "topic", dds::expand(dds::topics::camera_image_info, cam));
      write_align("image_" + cam, stamps);
      rep.samples["images/" + cam] = stamps.size();
    }
  }

  void actions(hid_t g) {
    h5::Id act = h5::create_group(g, "actions");
    const size_t na = d.actions.rows.size();
    describe(h5::write_f64(act.get(), "joint_positions", d.actions.columns(0, 7), na, 7, deflate).get(),
             {"rad", "", "leader joint positions: the follower's setpoint (sa/leader/joint_state)"});
    describe(h5::write_f64(act.get(), "joint_velocities", d.actions.columns(7, 7), na, 7, deflate).get(),
             {"rad/s", "", "leader joint velocities"});
    describe(h5::write_i64(act.get(), "timestamps_ns", d.actions.stamps(), deflate).get(),
             {"ns", "", "capture stamps of the leader joint state"});
    write_align("actions", d.actions.stamps());
    rep.samples["actions"] = na;
  }

  // eta with its skill, f_ff, and the contact state.
  void shared_autonomy(hid_t g) {
    h5::Id sa_g = h5::create_group(g, "shared_autonomy");
    const size_t ne = d.eta.rows.size();
    describe(h5::write_f64(sa_g.get(), "eta", d.eta.columns(0, 1), ne, 0, deflate).get(),
             {"1", "", "autonomy level eta (0 operator only .. 1 skill fully on) (sa/shared/autonomy)"});
    {
      std::vector<std::string> skill;
      for (const auto& r : d.eta.rows) skill.push_back(d.skill[static_cast<size_t>(r.v[1])]);
      describe(h5::write_strings(sa_g.get(), "skill", skill).get(), {"", "", "active skill name per eta sample"});
    }
    describe(h5::write_i64(sa_g.get(), "eta_timestamps_ns", d.eta.stamps(), deflate).get(),
             {"ns", "", "capture stamps of eta / skill"});
    const size_t nf = d.f_ff.rows.size();
    describe(h5::write_f64(sa_g.get(), "f_ff", d.f_ff.columns(0, 6), nf, 6, deflate).get(),
             {"N, Nm", "EE", "skill feed-forward wrench (fx, fy, fz, mx, my, mz), EE frame (sa/skill/wrench)"});
    describe(h5::write_i64(sa_g.get(), "f_ff_timestamps_ns", d.f_ff.stamps(), deflate).get(),
             {"ns", "", "capture stamps of f_ff"});
    contact(sa_g.get());
    write_align("eta", d.eta.stamps());
    write_align("f_ff", d.f_ff.stamps());
    write_align("phase", d.contact.stamps());
    rep.samples["eta"] = ne;
    rep.samples["f_ff"] = nf;
    rep.samples["phase"] = d.contact.rows.size();
  }

  void contact(hid_t sa_g) {
    const size_t nc = d.contact.rows.size();
    {
      std::vector<int32_t> phase;
      for (const auto& r : d.contact.rows) phase.push_back(static_cast<int32_t>(r.v[0]));
      h5::Id ds = h5::write_i32(sa_g, "phase", phase, deflate);
      describe(ds.get(), {"enum", "", "contact phase (sa/shared/contact_state): see phase_names"});
      h5::attr_string(ds.get(), "phase_names", "free,surface,rim,inserting,jammed,inserted");
    }
    describe(h5::write_f64(sa_g, "lateral_force", d.contact.columns(1, 1), nc, 0, deflate).get(),
             {"N", "EE", "lateral contact force ||f_xy|| in the EE frame"});
    describe(h5::write_f64(sa_g, "axial_force", d.contact.columns(2, 1), nc, 0, deflate).get(),
             {"N", "EE", "axial force pressing the peg in"});
    describe(h5::write_f64(sa_g, "depth", d.contact.columns(3, 1), nc, 0, deflate).get(),
             {"m", "", "estimated insertion depth below the hole's top surface"});
    describe(h5::write_i64(sa_g, "phase_timestamps_ns", d.contact.stamps(), deflate).get(),
             {"ns", "", "capture stamps of phase / lateral_force / axial_force / depth"});
  }
};

void write_episode(hid_t file, const std::string& name, const logger::EpisodeSummary& e, EpisodeData& d,
                   int deflate, EpisodeExport& rep) {
  for (Stream* s : {&d.joint_state, &d.ee_pose, &d.ee_wrench, &d.actions, &d.eta, &d.f_ff, &d.contact}) s->sort();
  for (auto& [cam, c] : d.cameras) {
    std::stable_sort(c.frames.begin(), c.frames.end(), [](const Image& a, const Image& b) { return a.t < b.t; });
  }
  h5::Id g = h5::create_group(file, name);
  write_episode_attributes(g.get(), e, d);
  EpisodeWriter w{d, deflate, rep, d.joint_state.stamps(), {}};
  h5::Id obs = h5::create_group(g.get(), "observations");
  w.observations(obs.get());
  w.align_g = h5::create_group(g.get(), "align");
  w.write_align("ee_pose", d.ee_pose.stamps());
  w.write_align("ee_wrench", d.ee_wrench.stamps());
  w.images(obs.get());
  w.actions(g.get());
  w.shared_autonomy(g.get());
  rep.control_ticks = d.joint_state.rows.size();
}

template <class T>
bool decode(logger::SampleCodec& codec, const dds_topic_descriptor_t* desc, std::span<const std::byte> data, T& out) {
  std::memset(&out, 0, sizeof out);
  return codec.decode(desc, data, &out);
}

// Refuses outputs that would destroy data or cannot be an HDF5 file. Throws ConfigError.
void check_output(const fs::path& in, const fs::path& out, bool overwrite) {
  std::error_code ec;
  const auto st = fs::status(out, ec);
  if (fs::exists(st)) {
    if (fs::equivalent(in, out, ec)) {
      throw ConfigError(out.string() + " is the recording being exported: give another output file");
    }
    if (fs::is_directory(st)) {
      throw ConfigError(out.string() + " is a directory: give a file name, e.g. " +
                        (out / in.filename()).replace_extension(".h5").string());
    }
    if (!is_hdf5_file(out)) throw ConfigError(out.string() + " exists and is not an HDF5 file: not overwriting it");
    if (!overwrite) throw ConfigError(out.string() + " exists: --force replaces it");
  }
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw ConfigError("the folder of " + out.string() + " does not exist");
}

// A unique temporary file beside `out`, removed when this goes out of scope unless
// moved over `out` with commit().
class TempOutput {
 public:
  explicit TempOutput(const fs::path& out) : out_(out) {
    const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
    std::string tmpl = (dir / ("." + out.filename().string() + ".tmp-XXXXXX")).string();
    const int fd = ::mkstemp(tmpl.data());
    if (fd < 0) {
      throw RuntimeError("cannot create a temporary file beside " + out.string() + ": " + std::strerror(errno));
    }
    ::close(fd);
    path_ = tmpl;
  }
  ~TempOutput() {
    std::error_code ec;
    if (!path_.empty()) fs::remove(path_, ec);
  }
  TempOutput(const TempOutput&) = delete;
  TempOutput& operator=(const TempOutput&) = delete;
  const fs::path& path() const noexcept { return path_; }
  void commit() {
    std::error_code ec;
    fs::rename(path_, out_, ec);
    if (ec) throw RuntimeError("cannot move " + path_.string() + " to " + out_.string() + ": " + ec.message());
    path_.clear();
  }

 private:
  fs::path out_, path_;
};

// The episodes to export: those in the recording's index that options.episodes names
// (all when it names none), or the whole recording as episode 0 when it has no index.
std::vector<logger::EpisodeSummary> select_episodes(const logger::RecordingSummary& sum, const fs::path& mcap_path,
                                                    const ExportOptions& options, ExportReport& rep) {
  std::vector<logger::EpisodeSummary> episodes = sum.episodes;
  if (episodes.empty()) {
    if (!options.whole_if_no_episodes) throw ConfigError(mcap_path.string() + ": no episodes in the recording");
    logger::EpisodeSummary whole;
    whole.index = 0;
    whole.start_ns = sum.start_ns;
    whole.end_ns = sum.end_ns;
    whole.meta = {{"index", "0"}, {"whole_recording", "true"}, {"health", "unknown (no episode index)"}};
    episodes.push_back(whole);
    rep.warnings.push_back("no episode index in the recording: exported the whole recording as episode 0");
  }
  if (options.episodes.empty()) return episodes;
  std::vector<logger::EpisodeSummary> chosen;
  for (uint32_t want : options.episodes) {
    auto it = std::find_if(episodes.begin(), episodes.end(), [&](const auto& e) { return e.index == want; });
    if (it == episodes.end()) {
      std::string have;
      for (const auto& e : episodes) have += (have.empty() ? "" : ", ") + std::to_string(e.index);
      throw ConfigError("episode " + std::to_string(want) + " is not in " + mcap_path.string() +
                        " (episodes: " + (have.empty() ? "none" : have) + ")");
    }
    chosen.push_back(*it);
  }
  return chosen;
}

// Decodes an episode's samples into EpisodeData, counting those it cannot decode.
struct EpisodeReader {
  const std::string t_follower = dds::topics::follower_joint_state().name;
  const std::string t_pose = dds::topics::follower_ee_pose().name;
  const std::string t_wrench = dds::topics::follower_ee_wrench().name;
  const std::string t_leader = dds::topics::leader_joint_state().name;
  const std::string t_eta = dds::topics::autonomy_level().name;
  const std::string t_fff = dds::topics::skill_wrench().name;
  const std::string t_contact = dds::topics::contact_state().name;
  logger::SampleCodec codec;
  bool images = false;

  EpisodeData read(mcap::Reader& reader, const logger::EpisodeSummary& e, ExportReport& rep) {
    EpisodeData d;
    mcap::ReadOptions ro;
    ro.order = mcap::ReadOrder::log_time;
    ro.start_time = e.start_ns;
    ro.end_time = e.end_ns;
    reader.read_messages(ro, [&](const mcap::MessageView& m) {
      if (!add(m.channel->topic, m.data, d)) ++rep.undecodable;
      return true;
    });
    // A camera seen only through its frame infos has no images to write.
    for (auto it = d.cameras.begin(); it != d.cameras.end();) {
      it = it->second.frames.empty() ? d.cameras.erase(it) : std::next(it);
    }
    return d;
  }

  // False if the sample of a known topic does not decode.
  bool add(const std::string& topic, std::span<const std::byte> data, EpisodeData& d) {
    if (topic == t_follower || topic == t_leader) {
      sa_msg_JointState s;
      if (!decode(codec, &sa_msg_JointState_desc, data, s)) return false;
      if (topic == t_follower) {
        d.joint_state.add(s.header.stamp_ns, {span_of(s.q, 7), span_of(s.dq, 7), span_of(s.tau_ext, 7)});
      } else {
        d.actions.add(s.header.stamp_ns, {span_of(s.q, 7), span_of(s.dq, 7)});
      }
    } else if (topic == t_pose) {
      sa_msg_EePose s;
      if (!decode(codec, &sa_msg_EePose_desc, data, s)) return false;
      d.ee_pose.add(s.header.stamp_ns, {span_of(s.position, 3), span_of(s.quaternion, 4), span_of(s.velocity, 6)});
    } else if (topic == t_wrench || topic == t_fff) {
      sa_msg_Wrench s;
      if (!decode(codec, &sa_msg_Wrench_desc, data, s)) return false;
      (topic == t_wrench ? d.ee_wrench : d.f_ff).add(s.header.stamp_ns, {span_of(s.force, 3), span_of(s.torque, 3)});
    } else if (topic == t_eta) {
      sa_msg_AutonomyLevel s;
      if (!decode(codec, &sa_msg_AutonomyLevel_desc, data, s)) return false;
      const double skill_row = static_cast<double>(d.skill.size());
      d.skill.emplace_back(s.skill);
      const double v[2] = {s.eta, skill_row};
      d.eta.add(s.header.stamp_ns, {span_of(v, 2)});
    } else if (topic == t_contact) {
      sa_msg_ContactState s;
      if (!decode(codec, &sa_msg_ContactState_desc, data, s)) return false;
      const double v[4] = {static_cast<double>(s.phase), s.lateral_force, s.axial_force, s.depth};
      d.contact.add(s.header.stamp_ns, {span_of(v, 4)});
    } else if (images) {
      return add_camera(topic, data, d);
    }
    return true;
  }

  bool add_camera(const std::string& topic, std::span<const std::byte> data, EpisodeData& d) {
    const dds::TopicInfo* info = dds::find_topic(topic);
    if (info == nullptr) return true;
    if (info->id == "camera_image") {
      foxglove_CompressedImage img;
      const bool ok = decode(codec, &foxglove_CompressedImage_desc, data, img);
      if (ok) {
        Image f;
        f.t = static_cast<int64_t>(img.timestamp.sec) * 1'000'000'000 + img.timestamp.nsec;
        f.data.assign(img.data._buffer, img.data._buffer + img.data._length);
        f.format = img.format ? img.format : "";
        d.cameras[*dds::template_argument(*info, topic)].frames.push_back(std::move(f));
      }
      dds_sample_free(&img, &foxglove_CompressedImage_desc, DDS_FREE_CONTENTS);
      return ok;
    }
    if (info->id == "camera_frame_info") {
      sa_msg_CameraFrameInfo s;
      if (!decode(codec, &sa_msg_CameraFrameInfo_desc, data, s)) return false;
      auto& c = d.cameras[*dds::template_argument(*info, topic)];
      if (c.width == 0) {
        c.width = s.width;
        c.height = s.height;
      }
    }
    return true;
  }
};

}  // namespace

bool is_hdf5_file(const fs::path& path) {
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return false;
  // The superblock may follow a user block of 512 bytes times a power of two.
  for (uint64_t at = 0; at + sizeof kSignature <= size; at = at == 0 ? 512 : at * 2) {
    char b[sizeof kSignature];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(b, sizeof b)) return false;
    if (std::memcmp(b, kSignature, sizeof b) == 0) return true;
  }
  return false;
}

std::vector<uint32_t> parse_episode_list(const std::string& text) {
  std::vector<uint32_t> out;
  size_t i = 0;
  auto num = [&](const std::string& s) -> uint32_t {
    size_t used = 0;
    unsigned long v = 0;
    try {
      v = std::stoul(s, &used);
    } catch (...) {
      used = 0;
    }
    if (used != s.size() || s.empty() || v > 1000000) {
      throw ConfigError("--episodes: '" + s + "' is not an episode index (e.g. 0,2,5-7)");
    }
    return static_cast<uint32_t>(v);
  };
  while (i <= text.size()) {
    size_t j = text.find(',', i);
    if (j == std::string::npos) j = text.size();
    const std::string item = text.substr(i, j - i);
    if (!item.empty()) {
      const size_t dash = item.find('-');
      if (dash == std::string::npos) {
        out.push_back(num(item));
      } else {
        const uint32_t a = num(item.substr(0, dash)), b = num(item.substr(dash + 1));
        if (b < a) throw ConfigError("--episodes: range '" + item + "' runs backwards");
        for (uint32_t k = a; k <= b; ++k) out.push_back(k);
      }
    }
    i = j + 1;
  }
  if (out.empty()) throw ConfigError("--episodes: empty list");
  return out;
}

ExportReport export_hdf5(const fs::path& mcap_path, const fs::path& h5_path, const ExportOptions& options) {
  ExportReport rep;
  if (options.deflate < 0 || options.deflate > 9) throw ConfigError("export: deflate must be 0..9");
  check_output(mcap_path, h5_path, options.overwrite);
  const logger::RecordingSummary sum = logger::summarize_recording(mcap_path);
  if (!sum.has_summary) {
    throw RuntimeError(mcap_path.string() + ": no valid summary (" + sum.summary_problem +
                       "); run `sa recording recover " + mcap_path.string() + "` first");
  }
  const std::vector<logger::EpisodeSummary> episodes = select_episodes(sum, mcap_path, options, rep);

  EpisodeReader episode_reader;
  episode_reader.images = options.images;
  mcap::Reader reader(mcap_path);
  TempOutput tmp(h5_path);
  {
    h5::Id file = h5::create_file(tmp.path().string());
    write_root_attributes(file.get(), mcap_path, sum);
    for (const auto& e : episodes) {
      EpisodeData d = episode_reader.read(reader, e, rep);
      EpisodeExport ex;
      ex.index = e.index;
      ex.group = "/episode_" + std::to_string(e.index);
      ex.duration_s = e.end_ns > e.start_ns ? static_cast<double>(e.end_ns - e.start_ns) * 1e-9 : 0.0;
      if (d.joint_state.rows.empty()) {
        rep.warnings.push_back("episode " + std::to_string(e.index) + ": no " + episode_reader.t_follower +
                               " samples (align/ is empty)");
      }
      write_episode(file.get(), ex.group.substr(1), e, d, options.deflate, ex);
      rep.episodes.push_back(std::move(ex));
    }
    file.close(tmp.path().string());
  }
  tmp.commit();
  if (rep.undecodable > 0) {
    rep.warnings.push_back(std::to_string(rep.undecodable) + " samples could not be decoded and were skipped");
  }
  return rep;
}

}  // namespace sa::exporter
