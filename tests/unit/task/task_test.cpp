// Tasks as data: the shipped files encode SPEC §4's table, geometry follows the clearance
// definition, a new task is a file, and bad files fail with file:line.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "sa/common/error.hpp"
#include "sa/task/task.hpp"

namespace sa::task {
namespace {

namespace fs = std::filesystem;

struct Row {
  const char* name;
  Shape shape;
  double size0, size1, length, clearance;  // mm
  const char* peg;
  const char* hole;
};

// SPEC §4 table.
constexpr Row kSpec[] = {
    {"A", Shape::kCircle, 40, 0, 50, 0.25, "PAM", "PLA"},     {"B", Shape::kCircle, 40, 0, 50, 0.13, "PAM", "PLA"},
    {"C", Shape::kCircle, 40, 0, 50, 0.07, "PAM", "PLA"},     {"D", Shape::kRectangle, 35, 25, 60, 0.10, "PLA", "PLA"},
    {"E", Shape::kHexagon, 11, 0, 50, 0.10, "PLA", "PLA"},    {"F", Shape::kCircle, 20, 0, 50, 0.02, "PAM", "aluminium"},
};

TEST(Task, ShippedTasksMatchTheSpecTable) {
  const auto names = list_tasks();
  for (const Row& r : kSpec) {
    EXPECT_NE(std::find(names.begin(), names.end(), r.name), names.end()) << r.name;
    const Task t = load_task(r.name);
    EXPECT_EQ(t.name, r.name);
    EXPECT_EQ(t.shape, r.shape);
    EXPECT_NEAR(t.peg_size[0], r.size0 * 1e-3, 1e-12);
    EXPECT_NEAR(t.peg_size[1], r.size1 * 1e-3, 1e-12);
    EXPECT_NEAR(t.peg_length, r.length * 1e-3, 1e-12);
    EXPECT_NEAR(t.clearance, r.clearance * 1e-3, 1e-12);
    EXPECT_EQ(t.peg_material, r.peg);
    EXPECT_EQ(t.hole_material, r.hole);
    EXPECT_NEAR(t.hole_depth, 0.030, 1e-12);     // SPEC default
    EXPECT_NEAR(t.success_depth, 0.025, 1e-12);  // SPEC default
    EXPECT_GT(t.friction, 0.0);
    EXPECT_LT(t.friction, 1.0);
  }
}

TEST(Task, BoreIsThePegGrownByHalfTheClearanceOnEveryFace) {
  for (const Row& r : kSpec) {
    const Task t = load_task(r.name);
    const Profile peg = t.peg_profile(), bore = t.bore_profile();
    // Every peg boundary point, pushed outward by its normal by clearance/2, lies on the bore.
    for (const auto& s : peg.samples()) {
      if (s.vertex) continue;  // a corner moves along its bisector by more
      EXPECT_NEAR(bore.signed_distance(s.point + 0.5 * t.clearance * s.normal), 0.0, 1e-12) << r.name;
    }
    // The radial gap is what an aligned peg can move toward any face.
    EXPECT_NEAR(t.radial_clearance(), 0.5 * r.clearance * 1e-3, 1e-15);
  }
  // Hexagon: across-flats grows by the clearance.
  const Task e = load_task("E");
  const double flats_peg = 2 * e.peg_profile().face_offsets()[0];
  const double flats_bore = 2 * e.bore_profile().face_offsets()[0];
  EXPECT_NEAR(flats_peg, std::sqrt(3.0) * 0.011, 1e-12);
  EXPECT_NEAR(flats_bore - flats_peg, 0.1e-3, 1e-12);
}

// Chamfers come from each part's process (materials.yaml) unless the task says otherwise;
// the lead-in's reach and entry depth follow from them.
TEST(Task, ChamfersFollowTheProcessOfEachPart) {
  const Task a = load_task("A");  // PAM (cnc) peg in a PLA (printed) hole
  EXPECT_EQ(a.peg_process, "cnc");
  EXPECT_EQ(a.hole_process, "printed");
  EXPECT_NEAR(a.peg_chamfer.width, 0.5e-3, 1e-15);
  EXPECT_NEAR(a.hole_chamfer.width, 0.4e-3, 1e-15);
  EXPECT_NEAR(a.hole_chamfer.angle, std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(a.hole_chamfer.depth(), 0.4e-3, 1e-12);  // 45 deg: as deep as wide
  EXPECT_NEAR(a.lead_in_reach(), 0.9e-3 + 0.125e-3, 1e-12);
  EXPECT_NEAR(a.entry_depth(), 0.9e-3, 1e-12);
  const Task f = load_task("F");  // PAM in aluminium: both cnc
  EXPECT_NEAR(f.hole_chamfer.width, 0.5e-3, 1e-15);
  // The geometry handed to the collider carries them.
  EXPECT_NEAR(a.hole_geometry().mouth_chamfer.width, a.hole_chamfer.width, 0);
  EXPECT_NEAR(a.peg_geometry().tip_chamfer.width, a.peg_chamfer.width, 0);
  EXPECT_GT(a.hole_geometry().edge_radius, 0.0);
}

// The contact model: the larger of the Hertz secant stiffness at the design load and the
// stiffness that keeps the overlap at that load below clearance / 4; damping for e = 0.5.
TEST(Task, ContactStiffnessKeepsTheOverlapBelowAQuarterOfTheClearance) {
  for (const Row& r : kSpec) {
    const Task t = load_task(r.name);
    const ContactProperties& c = t.contact;
    EXPECT_NEAR(c.design_force, 80.0 / t.friction, 1e-9) << r.name;
    EXPECT_LE(c.design_force / c.stiffness, 0.25 * t.clearance * (1 + 1e-12)) << r.name;
    EXPECT_DOUBLE_EQ(c.stiffness, std::max(c.elastic_stiffness, c.overlap_stiffness)) << r.name;
    // Hertz, independently: d = (3 F / (4 E* sqrt(R)))^(2/3).
    const double d = std::pow(3 * c.design_force / (4 * c.effective_modulus * std::sqrt(c.edge_radius)), 2.0 / 3.0);
    EXPECT_NEAR(c.elastic_stiffness, c.design_force / d, 1e-6 * c.elastic_stiffness) << r.name;
    // e = exp(-zeta pi / sqrt(1 - zeta^2)) for the linear spring-dashpot, m = the peg.
    const double zeta = c.damping / (2 * std::sqrt(c.stiffness * t.peg_inertia().mass));
    EXPECT_NEAR(std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)), c.restitution, 1e-9) << r.name;
  }
  // PAM on aluminium is stiffer than PAM on PLA (E* 3.4 vs 1.7 GPa).
  EXPECT_GT(load_task("F").contact.effective_modulus, 1.9 * load_task("A").contact.effective_modulus);
}

TEST(Task, PegInertiaIsThatOfTheSolidPrism) {
  const Task c = load_task("C");
  const auto I = c.peg_inertia();
  const double m = c.peg_density * std::numbers::pi * 0.02 * 0.02 * 0.05;
  EXPECT_NEAR(I.mass, m, 1e-12);
  EXPECT_NEAR(I.com.z(), -0.025, 1e-15);
  EXPECT_NEAR(I.inertia(0, 0), m * (3 * 0.02 * 0.02 + 0.05 * 0.05) / 12, 1e-12);
  EXPECT_NEAR(I.inertia(2, 2), 0.5 * m * 0.02 * 0.02, 1e-12);
  // Tool: EE at the tip, peg_length beyond the hand TCP along z_F.
  const auto tool = c.peg_tool();
  EXPECT_NEAR(tool.F_T_EE.translation().z(), robot_model::kPandaHandTcpOffset + 0.05, 1e-15);
  EXPECT_NEAR(tool.payload.mass, m + 0.73, 1e-12);
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("sa_sim_task_test_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(Task, ANewTaskIsJustAFile) {
  TempDir dir;
  dir.write("materials.yaml", "materials:\n  steel: {density_kg_m3: 7850}\n  PLA: {density_kg_m3: 1240}\nfriction:\n  PLA/steel: 0.4\n");
  const fs::path p = dir.write("G.yaml",
                               "name: G\nshape: rectangle\npeg: {size_mm: [20, 10], length_mm: 40, material: steel}\n"
                               "hole: {clearance_mm: 0.05, depth_mm: 20, material: PLA, position_m: [0.4, 0.1, 0.2], "
                               "rpy_deg: [0, 0, 90]}\nsuccess_depth_mm: 15\n");
  const Task g = load_task(p.string());
  EXPECT_EQ(g.shape, Shape::kRectangle);
  EXPECT_NEAR(g.friction, 0.4, 1e-15);  // from the pair, either order
  EXPECT_NEAR(g.peg_density, 7850, 1e-9);
  EXPECT_NEAR(g.success_depth, 0.015, 1e-15);
  EXPECT_NEAR(g.O_T_H.translation().y(), 0.1, 1e-15);
  EXPECT_NEAR(g.O_T_H.linear()(1, 0), 1.0, 1e-12);  // yaw 90 deg: x_H = y_O
  EXPECT_TRUE(g.peg_chamfer.sharp());  // no process given: sharp edges
  // A chamfer in the task file, and 0 for a sharp edge.
  const fs::path q = dir.write("H.yaml",
                               "name: H\nshape: circle\npeg: {size_mm: 20, length_mm: 40, material: steel, chamfer: 0}\n"
                               "hole: {clearance_mm: 0.05, depth_mm: 20, material: PLA, chamfer: {width_mm: 0.8, angle_deg: 30}}\n"
                               "success_depth_mm: 15\n");
  const Task h = load_task(q.string());
  EXPECT_TRUE(h.peg_chamfer.sharp());
  EXPECT_NEAR(h.hole_chamfer.width, 0.8e-3, 1e-15);
  EXPECT_NEAR(h.hole_chamfer.depth(), 0.8e-3 * std::tan(std::numbers::pi / 6), 1e-12);
  // By name, through SA_SIM_TASKS_DIR.
  ::setenv("SA_SIM_TASKS_DIR", dir.path().c_str(), 1);
  EXPECT_EQ(list_tasks(), (std::vector<std::string>{"G", "H"}));
  EXPECT_EQ(load_task("G").name, "G");
  ::unsetenv("SA_SIM_TASKS_DIR");
}

void expect_error(const TempDir& dir, const std::string& body, const std::string& where, const std::string& what) {
  const fs::path p = dir.write("bad.yaml", body);
  try {
    load_task(p.string());
    ADD_FAILURE() << "no error for:\n" << body;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(Task, BadFilesFailWithFileAndLine) {
  TempDir dir;
  dir.write("materials.yaml", "materials:\n  PAM: {density_kg_m3: 1140}\n  PLA: {density_kg_m3: 1240}\nfriction:\n  PAM/PLA: 0.3\n");
  expect_error(dir, "shape: circle\npeg: {size_mm: 40, material: PAM, chamfer: {width_mm: 15}}\nhole: {clearance_mm: 0.1, material: PLA}\n",
               "bad.yaml", "peg chamfer");
  expect_error(dir, "shape: circle\npeg: {size_mm: 40, material: PAM}\nhole: {clearance_mm: 0.1, material: PLA, chamfer: {angle_deg: 5}}\n",
               "bad.yaml:3", "angle_deg");
  expect_error(dir, "shape: circle\npeg: {size_mm: 40, material: PAM}\nhole: {clearance_mm: 0.1, material: PLA, chamfer: yes}\n",
               "bad.yaml:3", "chamfer must be 0");
  dir.write("materials.yaml", "materials:\n  PLA: {density_kg_m3: 1240}\nfriction:\n  PLA/PLA: 0.35\n");
  const std::string ok_peg = "peg: {size_mm: 40, length_mm: 50, material: PLA}\n";
  expect_error(dir, "shape: circle\n" + ok_peg + "hole: {clearance_mm: 0.1, depth_mm: 30, material: PLA}\nsucess_depth_mm: 25\n",
               "bad.yaml:4", "unknown parameter 'sucess_depth_mm'");
  expect_error(dir, "shape: triangle\n" + ok_peg, "bad.yaml:1", "triangle");
  expect_error(dir, "shape: circle\n" + ok_peg + "hole:\n  clearance_mm: -1\n", "bad.yaml:4", "clearance_mm");
  expect_error(dir, "shape: rectangle\n" + ok_peg, "bad.yaml:2", "needs 2 value(s)");
  expect_error(dir, "shape: circle\npeg: {size_mm: 40, length_mm: 50, material: wood}\n", "bad.yaml", "wood");
  expect_error(dir, "shape: circle\n" + ok_peg + "hole: {depth_mm: 30}\nsuccess_depth_mm: 40\n", "bad.yaml:4",
               "exceeds hole.depth_mm");
  expect_error(dir, "shape: circle\npeg: [1, 2\n", "bad.yaml:", "YAML syntax error");
  // Found by the task fuzzer: a complex key threw yaml-cpp's conversion error out of the loader.
  expect_error(dir, "? {a: b}\nshape: circle\n" + ok_peg, "bad.yaml:1", "a key must be a plain name");
  expect_error(dir, "shape: circle\npeg: {size_mm: 40, ? [x]: 1, material: PLA}\n", "bad.yaml:2",
               "a key must be a plain name");
  EXPECT_THROW(load_task("no_such_task"), ConfigError);
}

}  // namespace
}  // namespace sa::task
