// The 1 kHz functions allocate nothing: malloc is interposed (glibc) and counted while
// they run. operator new and Eigen's dynamic matrices both end in malloc.
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>

#include <gtest/gtest.h>

#include "sa/robot_model/robot_model.hpp"
#include "sa/robot_model/tool.hpp"

// gcc says __SANITIZE_ADDRESS__; clang 14 only answers __has_feature.
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SA_SANITIZED 1
#endif
#endif
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && !defined(SA_SANITIZED)
#define SA_COUNT_MALLOC 1
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace sa::robot_model {
namespace {

TEST(Allocation, ComputeFunctionsDoNotAllocate) {
#ifndef SA_COUNT_MALLOC
  GTEST_SKIP() << "malloc interposition needs glibc without sanitizers";
#else
  RobotModel model(panda_description());
  const Tool tool = default_peg_tool();
  model.set_tool(tool.F_T_EE);
  model.set_payload(tool.payload);
  ModelData d;
  const Vector7 q = panda_ready_q();
  const Vector7 dq = Vector7::Constant(0.3);
  Eigen::Isometry3d target = model.ee_pose(q, d);
  target.translation().x() += 0.05;
  Vector7 q_ik;

  // The counter works: a heap allocation is seen.
  g_mallocs = 0;
  g_counting = true;
  std::array<double, 64>* volatile probe = new std::array<double, 64>;  // volatile: not elided
  g_counting = false;
  delete probe;
  ASSERT_EQ(g_mallocs.load(), 1);

  g_mallocs = 0;
  g_counting = true;
  model.update(q, dq, d);
  model.forward_kinematics(q, d);
  model.jacobians(q, d);
  model.mass_matrix(q, d);
  model.coriolis(q, dq, d);
  model.gravity(q, d);
  Vector7 sink = model.inverse_dynamics(q, dq, dq, d);
  sink += model.forward_dynamics(q, dq, dq, d);
  double e = model.kinetic_energy(q, dq, d) + model.potential_energy(q, d);
  const bool ok = model.inverse_kinematics(target, q, q_ik, d);
  e += rotation_error(target.linear(), d.O_T[8].linear()).norm();
  g_counting = false;
  EXPECT_EQ(g_mallocs.load(), 0);
  EXPECT_TRUE(ok);
  EXPECT_TRUE(sink.allFinite() && std::isfinite(e));
#endif
}

}  // namespace
}  // namespace sa::robot_model
