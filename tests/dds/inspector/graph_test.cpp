// Graph rendering from a hand-made model, and the writer/reader compatibility rules on
// hand-made QoS objects (no network).
#include <gtest/gtest.h>

#include "sa/dds/qos.hpp"
#include "sa/inspector/discovery.hpp"
#include "sa/inspector/graph.hpp"

namespace {

using sa::inspector::EndpointInfo;

sa::inspector::GraphModel model() {
  sa::inspector::GraphModel g;
  g.domain = 7;
  sa::inspector::ComponentInfo a;
  a.component = "leader_control";
  a.type = "leader_control";
  a.process = "leader";
  a.host = "hostA";
  a.pid = 11;
  a.state = "ACTIVE";
  a.rate_measured_hz = 999.94;
  a.jitter_p99_us = 45.26;
  a.deadline_misses = 3;
  a.writes = {"sa/leader/joint_state"};
  a.reads = {"sa/follower/feedback_torque"};
  sa::inspector::ComponentInfo b = a;
  b.component = "follower_control";
  b.type = "follower_control";
  b.process = "follower";
  b.host = "hostB";
  b.pid = 12;
  b.age_s = 10;  // stale
  b.writes = {"sa/follower/feedback_torque"};
  b.reads = {"sa/leader/joint_state"};
  g.components = {a, b};
  g.others.push_back({"tool[5]@hostA", "hostA", {}, {"sa/status"}});
  return g;
}

TEST(GraphFormat, TableHasOneRowPerComponentAndTheirTopics) {
  const std::string t = sa::inspector::format_graph_table(model());
  EXPECT_NE(t.find("domain 7: 2 components (2 processes, 2 hosts), 1 other participant"), std::string::npos) << t;
  EXPECT_NE(t.find("leader_control       leader_control   hostA        leader[11]           ACTIVE        999.9       45.3        3"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("follower[12]         STALE"), std::string::npos) << t;
  EXPECT_NE(t.find("    writes sa/leader/joint_state\n    reads  sa/follower/feedback_torque\n"), std::string::npos) << t;
  EXPECT_NE(t.find("  tool[5]@hostA\n    reads  sa/status\n"), std::string::npos) << t;
}

TEST(GraphFormat, DotHasClustersNodesAndEdges) {
  const std::string d = sa::inspector::format_graph_dot(model());
  EXPECT_EQ(d.rfind("digraph sa_graph {", 0), 0u);
  EXPECT_NE(d.find("label=\"host hostA\""), std::string::npos);
  EXPECT_NE(d.find("label=\"host hostB\""), std::string::npos);
  EXPECT_NE(d.find("\"c:leader_control\" -> \"t:sa/leader/joint_state\";"), std::string::npos) << d;
  EXPECT_NE(d.find("\"t:sa/leader/joint_state\" -> \"c:follower_control\";"), std::string::npos) << d;
  EXPECT_NE(d.find("\"t:sa/status\" -> \"p:tool[5]@hostA\" [style=dashed];"), std::string::npos) << d;
  EXPECT_NE(d.find("color=red"), std::string::npos) << "the stale component is marked";
  EXPECT_EQ(d.back(), '\n');
}

EndpointInfo endpoint(bool writer, sa::dds::QosProfile profile, const char* type = "sa::msg::Wrench") {
  EndpointInfo e;
  e.writer = writer;
  e.topic = "t";
  e.type_name = type;
  auto q = sa::dds::make_qos(profile);
  e.qos = std::shared_ptr<const dds_qos_t>(q.release(), [](const dds_qos_t* x) { dds_delete_qos(const_cast<dds_qos_t*>(x)); });
  return e;
}

TEST(EndpointCompatibility, ClassicCausesOfNothingArrives) {
  using P = sa::dds::QosProfile;
  EXPECT_EQ(sa::inspector::endpoint_incompatibility(endpoint(true, P::control), endpoint(false, P::control)), "");
  EXPECT_EQ(sa::inspector::endpoint_incompatibility(endpoint(true, P::state), endpoint(false, P::stream)), "")
      << "a best-effort volatile reader takes anything";
  const std::string be = sa::inspector::endpoint_incompatibility(endpoint(true, P::control), endpoint(false, P::state));
  EXPECT_NE(be.find("reader requests reliable, writer offers best-effort"), std::string::npos) << be;
  EXPECT_NE(be.find("reader durability stronger than writer's"), std::string::npos) << be;
  const std::string dl = sa::inspector::endpoint_incompatibility(endpoint(true, P::stream), endpoint(false, P::control));
  EXPECT_NE(dl.find("writer deadline longer than the reader's"), std::string::npos) << dl;
  const std::string ty = sa::inspector::endpoint_incompatibility(endpoint(true, P::control),
                                                                 endpoint(false, P::control, "other::Type"));
  EXPECT_NE(ty.find("type names differ (writer sa::msg::Wrench, reader other::Type)"), std::string::npos) << ty;

  EndpointInfo w = endpoint(true, P::control), r = endpoint(false, P::control);
  dds_qos_t* wq = dds_create_qos();
  dds_copy_qos(wq, w.qos.get());
  const char* parts_w[] = {"left"};
  dds_qset_partition(wq, 1, parts_w);
  dds_qset_ownership(wq, DDS_OWNERSHIP_EXCLUSIVE);
  w.qos = std::shared_ptr<const dds_qos_t>(wq, [](const dds_qos_t* x) { dds_delete_qos(const_cast<dds_qos_t*>(x)); });
  const std::string pw = sa::inspector::endpoint_incompatibility(w, r);
  EXPECT_NE(pw.find("partitions do not overlap (writer left, reader \"\")"), std::string::npos) << pw;
  EXPECT_NE(pw.find("ownership kinds differ"), std::string::npos) << pw;
  dds_qos_t* rq = dds_create_qos();
  dds_copy_qos(rq, r.qos.get());
  const char* parts_r[] = {"l*"};
  dds_qset_partition(rq, 1, parts_r);
  dds_qset_ownership(rq, DDS_OWNERSHIP_EXCLUSIVE);
  r.qos = std::shared_ptr<const dds_qos_t>(rq, [](const dds_qos_t* x) { dds_delete_qos(const_cast<dds_qos_t*>(x)); });
  EXPECT_EQ(sa::inspector::endpoint_incompatibility(w, r), "") << "wildcard partition matches";
}

TEST(ClosestNames, SubstringsFirstThenEditDistance) {
  const std::vector<std::string> c = {"sa/leader/joint_state", "sa/follower/joint_state", "sa/status", "sa/task"};
  EXPECT_EQ(sa::inspector::closest_names("sa/leader/joint_stat", c, 1).front(), "sa/leader/joint_state");
  EXPECT_EQ(sa::inspector::closest_names("sa/stats", c, 1).front(), "sa/status");
  EXPECT_EQ(sa::inspector::closest_names("x", c, 10).size(), 4u);
}

}  // namespace
