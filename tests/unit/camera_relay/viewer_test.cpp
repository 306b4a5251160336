// The live viewer: a camera_relay with two sim cameras, the receiver and the MJPEG web
// server; the page, the streams and the stats over plain HTTP, then the page in headless
// Chromium with a screenshot check that both images are there and not blank.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "sa/camera_relay/camera_relay_node.hpp"
#include "sa/camera_relay/camera_viewer.hpp"
#include "sa/camera_relay/image_io.hpp"
#include "sa/dds/topic_registry.hpp"
#include "sa/robot_model/robot_description.hpp"
#include "sa/runtime/process_host.hpp"
#include "sa/runtime/registry.hpp"
#include "sa/test/support.hpp"

namespace {

using namespace sa::camera_relay;

// GET over a fresh connection; reads until `max_bytes` or the server closes.
std::string http_get(uint16_t port, const std::string& path, size_t max_bytes = 1 << 22, double timeout_s = 5.0) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{static_cast<time_t>(timeout_s), 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close(fd);
    return {};
  }
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  (void)!send(fd, req.data(), req.size(), 0);
  std::string out;
  char buf[65536];
  while (out.size() < max_bytes) {
    const ssize_t n = recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  return out;
}

std::string body_of(const std::string& response) {
  const size_t p = response.find("\r\n\r\n");
  return p == std::string::npos ? std::string() : response.substr(p + 4);
}

struct Publisher {
  sa::runtime::ProcessHost host;
  std::thread run;
  std::atomic<bool> stop{false};
  sa::dds::Writer<sa_msg_JointState> arm_out;
  std::thread arm;

  static sa::runtime::DeploymentSpec spec(uint32_t domain) {
    register_components(sa::runtime::ComponentRegistry::instance());
    return sa::runtime::parse_deployment(
        "name: viewer_test\nexecutor: realtime\ndomain: " + std::to_string(domain) +
            "\nprocesses:\n  - name: cameras\n    components:\n"
            "      - {type: camera_relay, name: cameras, rate_hz: 30, params: {task: C}}\n",
        "viewer_test.yaml");
  }
  static sa::runtime::HostOptions options() {
    sa::runtime::HostOptions o;
    o.install_signal_handlers = false;
    return o;
  }
  explicit Publisher(uint32_t domain) : host(spec(domain), "", options()) {
    host.configure();
    arm_out = sa::dds::Writer<sa_msg_JointState>(host.participant(), sa::dds::topics::follower_joint_state(), {}, "t");
    run = std::thread([this] { host.run(); });
    arm = std::thread([this] {
      while (!stop) {
        sa_msg_JointState js{};
        Eigen::Map<sa::robot_model::Vector7>(js.q) = sa::robot_model::panda_ready_q();
        arm_out.publish(js, sa::wall_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~Publisher() {
    stop = true;
    arm.join();
    host.stop_token().request("test done");
    run.join();
  }
};

TEST(CameraViewer, ServesThePageStreamsFramesAndStatsAndChromiumShowsBothImages) {
  const uint32_t domain = sa::test::unique_domain();
  Publisher pub(domain);
  sa::dds::Participant p(domain);
  sa::WallClock clock;
  CameraReceiver rx(p, clock);
  rx.add_camera("left");
  rx.add_camera("right");
  rx.start();
  ViewerOptions vo;
  vo.port = 0;  // ephemeral
  CameraViewer viewer(rx, vo);
  ASSERT_TRUE(rx.wait_frames(20.0)) << "no frames from the camera_relay";
  const uint16_t port = viewer.port();

  // The index page names both streams.
  const std::string index = http_get(port, "/");
  EXPECT_NE(index.find("200 OK"), std::string::npos);
  EXPECT_NE(index.find("src=\"/stream/left\""), std::string::npos);
  EXPECT_NE(index.find("src=\"/stream/right\""), std::string::npos);
  // A single frame decodes to the camera's size.
  const std::string frame = body_of(http_get(port, "/frame/left"));
  JpegDecoder dec;
  RgbImage im;
  ASSERT_TRUE(dec.decode_rgb(reinterpret_cast<const uint8_t*>(frame.data()), frame.size(), im)) << dec.error();
  EXPECT_EQ(im.width, 640);
  EXPECT_EQ(im.height, 480);
  // The stream is multipart MJPEG with several parts arriving.
  const std::string stream = http_get(port, "/stream/right", 300000);
  EXPECT_NE(stream.find("multipart/x-mixed-replace; boundary=saframe"), std::string::npos);
  size_t parts = 0;
  for (size_t at = stream.find("--saframe\r\nContent-Type: image/jpeg"); at != std::string::npos;
       at = stream.find("--saframe\r\nContent-Type: image/jpeg", at + 1)) {
    ++parts;
  }
  EXPECT_GE(parts, 3u);
  // Stats are JSON with a live rate for both cameras.
  const YAML::Node stats = YAML::Load(body_of(http_get(port, "/stats")));
  ASSERT_EQ(stats["cameras"].size(), 2u);
  for (const auto& c : stats["cameras"]) EXPECT_GT(c["fps"].as<double>(), 2.0);  // live, not a stale snapshot
  EXPECT_NE(http_get(port, "/stream/nosuch").find("404"), std::string::npos);
  EXPECT_NE(http_get(port, "/nothing").find("404"), std::string::npos);

  // Headless Chromium renders the page; the screenshot must show two non-blank images.
  const std::string chromium = "/usr/bin/chromium";
  if (!std::filesystem::exists(chromium)) GTEST_SKIP() << "no " << chromium << " (Debian package chromium)";
  const std::string dir = sa::test::temp_dir("camera_viewer_chromium");
  const std::string shot = dir + "/page.png";
  const std::string cmd = chromium +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --user-data-dir=" + dir + "/profile --window-size=1300,560 --timeout=4000"
                          " --screenshot=" + shot + " http://127.0.0.1:" + std::to_string(port) + "/ 2>&1";
  const auto r = sa::test::run_command(cmd, 60.0);
  ASSERT_TRUE(std::filesystem::exists(shot)) << "chromium wrote no screenshot: " << r.output;
  std::vector<uint8_t> bytes;
  std::string err;
  ASSERT_TRUE(read_file_bytes(shot, bytes, err)) << err;
  RgbImage page;
  ASSERT_TRUE(decode_image(bytes.data(), bytes.size(), dec, page, err)) << err;
  // Each half of the page: most of the image area is scene colours (not the page's dark
  // background, not the black of an image that never arrived), and the table is there.
  for (int half = 0; half < 2; ++half) {
    int scene = 0, table = 0, total = 0;
    for (int y = 20; y < std::min(page.height, 480); ++y) {
      for (int x = half * page.width / 2 + 10; x < (half + 1) * page.width / 2 - 10; ++x) {
        const Rgb c = page.at(x, y);
        ++total;
        const bool dark = c.r < 45 && c.g < 45 && c.b < 50;
        scene += !dark;
        table += std::abs(c.r - 176) < 25 && std::abs(c.g - 160) < 25 && std::abs(c.b - 132) < 25;
      }
    }
    EXPECT_GT(scene, total / 2) << "half " << half;
    EXPECT_GT(table, total / 10) << "half " << half;
  }
}

}  // namespace
