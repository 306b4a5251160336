#include "logger_test_source.hpp"

#include <map>
#include <optional>
#include <set>

#include "sa/common/key_values.hpp"
#include "sa/dds/topic_registry.hpp"

namespace sa::logger_test {
namespace {

struct Scheduled {
  int64_t at_ns;
  std::string a, b, c;
  bool done = false;
};

class Source final : public runtime::Component {
 public:
  void configure(runtime::ComponentContext& ctx, Params& p) override {
    ctx_ = &ctx;
    const std::vector<std::string> all = {"follower_joint_state", "follower_ee_pose", "follower_ee_wrench",
                                          "leader_joint_state",   "autonomy_level",   "skill_wrench",
                                          "contact_state"};
    for (const auto& t : p.get_strings("topics", all)) on_.insert(t);
    if (p.has("skip")) {
      for (const auto& kv : p.raw("skip")) skip_[kv.first.as<std::string>()] = kv.second.as<int>();
    }
    if (p.has("pause")) {
      for (const auto& kv : p.raw("pause")) {
        pause_[kv.first.as<std::string>()] = {s_to_ns(kv.second[0].as<double>()), s_to_ns(kv.second[1].as<double>())};
      }
    }
    image_bytes_ = static_cast<size_t>(p.get_int("image_bytes", 64, 1, 10'000'000));
    fps_ = p.get("camera_fps", 30.0, 1.0, 1000.0);
    for (const auto& c : p.get_strings("cameras", {})) {
      cams_.push_back({c, ctx.writer(dds::topics::camera_image(c)), ctx.writer(dds::topics::camera_frame_info(c)), 0});
    }
    if (p.has("events")) {
      for (const auto& e : p.raw("events")) {
        events_.push_back({s_to_ns(e["t"].as<double>()), e["kind"].as<std::string>(),
                           e["detail"] ? e["detail"].as<std::string>() : "",
                           e["source"] ? e["source"].as<std::string>() : ctx.name()});
      }
    }
    if (p.has("commands")) {
      for (const auto& e : p.raw("commands")) {
        commands_.push_back({s_to_ns(e["t"].as<double>()), e["args"].as<std::string>(),
                             e["target"] ? e["target"].as<std::string>() : "logger", ""});
      }
    }
    follower_ = ctx.writer(dds::topics::follower_joint_state());
    leader_ = ctx.writer(dds::topics::leader_joint_state());
    pose_ = ctx.writer(dds::topics::follower_ee_pose());
    wrench_ = ctx.writer(dds::topics::follower_ee_wrench());
    eta_ = ctx.writer(dds::topics::autonomy_level());
    fff_ = ctx.writer(dds::topics::skill_wrench());
    contact_ = ctx.writer(dds::topics::contact_state());
    events_out_ = ctx.writer(dds::topics::event());
    commands_out_ = ctx.writer(dds::topics::command());
    // Events from other sources (trial_monitor, follower_control) need writers with their names.
    for (const auto& e : events_) {
      if (!event_writers_.count(e.c)) {
        event_writers_.emplace(e.c, dds::Writer<sa_msg_Event>(ctx.participant(), dds::topics::event(),
                                                               ctx.qos_for("sa/event"), e.c));
      }
    }
  }

  void step(const runtime::TickInfo& t) noexcept override {
    const int64_t k = tick_of(t.now_ns);
    const int64_t now = t.now_ns;
    if (want("follower_joint_state", k, now)) {
      sa_msg_JointState s{};
      const auto v = expected_follower(k);
      for (int j = 0; j < 7; ++j) {
        s.q[j] = v[j];
        s.dq[j] = v[7 + j];
        s.tau_ext[j] = v[14 + j];
      }
      follower_.publish(s, now);
    }
    if (want("leader_joint_state", k, now)) {
      sa_msg_JointState s{};
      const auto v = expected_leader(k);
      for (int j = 0; j < 7; ++j) {
        s.q[j] = v[j];
        s.dq[j] = v[7 + j];
      }
      leader_.publish(s, now);
    }
    if (want("follower_ee_pose", k, now)) {
      sa_msg_EePose s{};
      const auto v = expected_pose(k);
      for (int i = 0; i < 3; ++i) s.position[i] = v[i];
      for (int i = 0; i < 4; ++i) s.quaternion[i] = v[3 + i];
      for (int i = 0; i < 6; ++i) s.velocity[i] = v[7 + i];
      pose_.publish(s, now);
    }
    if (want("follower_ee_wrench", k, now)) {
      sa_msg_Wrench s{};
      const auto v = expected_wrench(k);
      for (int i = 0; i < 3; ++i) {
        s.force[i] = v[i];
        s.torque[i] = v[3 + i];
      }
      wrench_.publish(s, now);
    }
    if (want("skill_wrench", k, now)) {
      sa_msg_Wrench s{};
      const auto v = expected_fff(k);
      for (int i = 0; i < 3; ++i) {
        s.force[i] = v[i];
        s.torque[i] = v[3 + i];
      }
      fff_.publish(s, now);
    }
    if (want("autonomy_level", k, now)) {
      sa_msg_AutonomyLevel s{};
      s.eta = expected_eta(k);
      copy_string(s.skill, expected_skill(k));
      copy_string(s.reason, "test");
      eta_.publish(s, now);
    }
    if (want("contact_state", k, now)) {
      sa_msg_ContactState s{};
      s.phase = static_cast<sa_msg_ContactPhase>(expected_phase(k));
      const auto v = expected_contact(k);
      s.lateral_force = v[0];
      s.axial_force = v[1];
      s.depth = v[2];
      contact_.publish(s, now);
    }
    const int64_t frame_period = static_cast<int64_t>(1e9 / fps_);
    for (auto& c : cams_) {
      if (now < c.next_ns) continue;
      c.next_ns += frame_period;
      pixels_.resize(image_bytes_);
      for (size_t i = 0; i < image_bytes_; ++i) pixels_[i] = expected_pixel(k, i);
      foxglove_CompressedImage img{};
      img.timestamp.sec = static_cast<uint32_t>(now / kNsPerSec);
      img.timestamp.nsec = static_cast<uint32_t>(now % kNsPerSec);
      img.frame_id = c.name.data();
      img.format = const_cast<char*>("jpeg");
      img.data._buffer = pixels_.data();
      img.data._length = static_cast<uint32_t>(pixels_.size());
      img.data._maximum = img.data._length;
      img.data._release = false;
      c.image.write(img);
      sa_msg_CameraFrameInfo fi{};
      copy_string(fi.camera, c.name);
      fi.width = 640;
      fi.height = 480;
      copy_string(fi.format, "jpeg");
      fi.encoded_bytes = img.data._length;
      c.info.publish(fi, now);
    }
    for (auto& e : events_) {
      if (e.done || now < e.at_ns) continue;
      e.done = true;
      sa_msg_Event m{};
      copy_string(m.kind, e.a);
      copy_string(m.detail, e.b);
      event_writers_.at(e.c).publish(m, now);
    }
    for (auto& c : commands_) {
      if (c.done || now < c.at_ns) continue;
      c.done = true;
      sa_msg_Command m{};
      copy_string(m.target, c.b);
      copy_string(m.verb, "episode");
      copy_string(m.args, c.a);
      m.request_id = static_cast<uint64_t>(k);
      commands_out_.publish(m, now);
    }
  }

 private:
  bool want(const std::string& topic, int64_t k, int64_t now) const {
    if (!on_.count(topic)) return false;
    auto s = skip_.find(topic);
    if (s != skip_.end() && k % s->second == s->second - 1) return false;
    auto p = pause_.find(topic);
    if (p != pause_.end() && now >= p->second.first && now < p->second.second) return false;
    return true;
  }

  struct Cam {
    std::string name;
    dds::Writer<foxglove_CompressedImage> image;
    dds::Writer<sa_msg_CameraFrameInfo> info;
    int64_t next_ns;
  };
  runtime::ComponentContext* ctx_ = nullptr;
  std::set<std::string> on_;
  std::map<std::string, int> skip_;
  std::map<std::string, std::pair<int64_t, int64_t>> pause_;
  size_t image_bytes_ = 64;
  double fps_ = 30;
  std::vector<Cam> cams_;
  std::vector<uint8_t> pixels_;
  std::vector<Scheduled> events_, commands_;
  std::map<std::string, dds::Writer<sa_msg_Event>> event_writers_;
  dds::Writer<sa_msg_JointState> follower_, leader_;
  dds::Writer<sa_msg_EePose> pose_;
  dds::Writer<sa_msg_Wrench> wrench_, fff_;
  dds::Writer<sa_msg_AutonomyLevel> eta_;
  dds::Writer<sa_msg_ContactState> contact_;
  dds::Writer<sa_msg_Event> events_out_;
  dds::Writer<sa_msg_Command> commands_out_;
};

}  // namespace

void register_source(runtime::ComponentRegistry& r) {
  r.add({"logger_test_source", "known signals, images, events and commands for the logger tests",
         [] { return std::make_unique<Source>(); }});
}

}  // namespace sa::logger_test
