// A publisher process for the inspector tests.
//   inspector_test_publisher --domain N [--rate HZ] [--mismatched-reader] [--opaque] [--duration S]
// Publishes sa::msg::Wrench on sa/follower/ee_wrench at --rate (absolute-time schedule,
// so the mean rate is exact even when single periods are late) with values derived from
// the sequence number:  force = (0.5 seq, -seq, 0.25), torque = (1.5, 2.5, 0.001 seq),
// source "test_pub", stamp = wall clock at write. --mismatched-reader adds a reliable,
// transient-local reader on the same best-effort topic (a QoS mismatch). --opaque adds a
// raw Cyclone writer of test::Opaque (not in the project IDL) on "test/opaque" at 20 Hz:
// magic 0xC0FFEE01, label "inspector", values {1.0, 2.0}.
#include <time.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "inspector_test_types.h"
#include "sa/common/time.hpp"
#include "sa/dds/endpoint.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

void sleep_until(int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / sa::kNsPerSec), static_cast<long>(t_ns % sa::kNsPerSec)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0 && !g_stop) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  uint32_t domain = 0;
  double rate = 1000.0, duration = 60.0;
  bool mismatched = false, opaque = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--domain" && i + 1 < argc) domain = static_cast<uint32_t>(std::atoi(argv[++i]));
    else if (a == "--rate" && i + 1 < argc) rate = std::atof(argv[++i]);
    else if (a == "--duration" && i + 1 < argc) duration = std::atof(argv[++i]);
    else if (a == "--mismatched-reader") mismatched = true;
    else if (a == "--opaque") opaque = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  sa::dds::Participant p(domain);
  sa::dds::Writer<sa_msg_Wrench> wrench(p, sa::dds::topics::follower_ee_wrench(), {}, "test_pub");
  sa::dds::Reader<sa_msg_Wrench> mismatched_reader;
  if (mismatched) {
    sa::dds::QosOptions o;
    o.profile = sa::dds::QosProfile::state;  // reliable + transient local vs a best-effort, volatile writer
    mismatched_reader = sa::dds::Reader<sa_msg_Wrench>(p, sa::dds::topics::follower_ee_wrench(), o);
  }
  sa::dds::Entity opaque_topic, opaque_writer;
  if (opaque) {
    opaque_topic = sa::dds::Entity(dds_create_topic(p.handle(), &test_Opaque_desc, "test/opaque", nullptr, nullptr));
    opaque_writer = sa::dds::Entity(dds_create_writer(p.handle(), opaque_topic.get(), nullptr, nullptr));
    if (opaque_writer.get() <= 0) {
      std::fprintf(stderr, "cannot create the test/opaque writer\n");
      return 1;
    }
  }
  std::printf("ready\n");
  std::fflush(stdout);

  const int64_t period = static_cast<int64_t>(1e9 / rate);
  const int64_t start = sa::monotonic_now_ns();
  const int64_t end = start + static_cast<int64_t>(duration * 1e9);
  int64_t next = start;
  uint64_t n = 0;
  double values[2] = {1.0, 2.0};
  char label[] = "inspector";
  while (!g_stop && next < end) {
    sa_msg_Wrench w{};
    const double seq = static_cast<double>(wrench.sequence() + 1);
    w.force[0] = 0.5 * seq;
    w.force[1] = -seq;
    w.force[2] = 0.25;
    w.torque[0] = 1.5;
    w.torque[1] = 2.5;
    w.torque[2] = 0.001 * seq;
    wrench.publish(w, sa::wall_now_ns());
    if (opaque && n % static_cast<uint64_t>(rate / 20.0 > 1 ? rate / 20.0 : 1) == 0) {
      test_Opaque o{};
      o.magic = 0xC0FFEE01u;
      o.label = label;
      o.values = {2, 2, values, false};
      dds_write(opaque_writer.get(), &o);
    }
    ++n;
    next += period;
    sleep_until(next);
  }
  return 0;
}
