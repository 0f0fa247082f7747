// Pinocchio's timings on the fixtures of bench/bench_dynamics.cpp, for a side-by-side comparison
// (bench/pinocchio/compare.py): the same URDFs and frames, the same state (std::mt19937(42),
// uniform(-1, 1) for q, qd, qdd and 10 uniform(-1, 1) for tau, drawn in Tandem's joint order) and
// the same benchmark names. Tandem's state is mapped to Pinocchio's by joint name (Pinocchio may
// order joints differently and takes (cos, sin) for a continuous joint).
//
// Pinocchio is the C++ library of the `pin` wheel (see CMakeLists.txt); tinyxml2, also from the
// wheel, reads the URDF to rebuild Tandem's joint order without linking Tandem (whose urdfdom is
// not the wheel's).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <pinocchio/parsers/urdf.hpp>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <tinyxml2.h>

namespace {

// Tandem's joint order (tandem::dynamics::build_model_from_urdf): depth-first from the root link
// over urdfdom's tree, fixed joints merged into their parent, a planar joint P becoming P_x, P_y,
// P_yaw. urdfdom keeps joints in a std::map, so the child joints of a link come in name order.
std::vector<std::string> tandem_joint_order(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
    throw std::runtime_error(path + ": cannot read the URDF: " + doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw std::runtime_error(path + ": no <robot> element");

  struct J {
    std::string type, parent, child;
  };
  std::map<std::string, J> joints;     // by name, as urdfdom stores them
  std::map<std::string, int> parents;  // link -> number of joints that have it as child
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
    parents.emplace(l->Attribute("name") ? l->Attribute("name") : "", 0);
  for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const auto* p = e->FirstChildElement("parent");
    const auto* c = e->FirstChildElement("child");
    if (!e->Attribute("name") || !e->Attribute("type") || !p || !c || !p->Attribute("link") ||
        !c->Attribute("link"))
      throw std::runtime_error(path + ": incomplete <joint>");
    joints[e->Attribute("name")] = {e->Attribute("type"), p->Attribute("link"),
                                    c->Attribute("link")};
    if (++parents[c->Attribute("link")] > 1)
      throw std::runtime_error(path + ": link '" + c->Attribute("link") + "' has two parents");
  }
  std::string root;
  for (const auto& [link, count] : parents) {
    if (count > 0) continue;
    if (!root.empty()) throw std::runtime_error(path + ": more than one root link");
    root = link;
  }
  if (root.empty()) throw std::runtime_error(path + ": no root link");
  std::map<std::string, std::vector<std::string>> child_joints;  // link -> joints, name order
  for (const auto& [name, j] : joints) child_joints[j.parent].push_back(name);

  std::vector<std::string> order;
  auto visit = [&](auto&& self, const std::string& link) -> void {
    for (const auto& name : child_joints[link]) {
      const J& j = joints.at(name);
      if (j.type == "revolute" || j.type == "continuous" || j.type == "prismatic") {
        order.push_back(name);
      } else if (j.type == "planar") {
        for (const char* s : {"_x", "_y", "_yaw"}) order.push_back(name + s);
      } else if (j.type != "fixed") {
        throw std::runtime_error(path + ": joint '" + name + "' of type " + j.type +
                                 " is not supported by Tandem");
      }
      self(self, j.child);
    }
  };
  visit(visit, root);
  return order;
}

struct Case {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  Eigen::VectorXd q, v, a, tau;  // Pinocchio's layout
  pinocchio::FrameIndex frame = 0;
  pinocchio::Data::Matrix6x J;
};

Case& get_case(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Case>> cases;
  auto it = cases.find(name);
  if (it != cases.end()) return *it->second;
  const std::map<std::string, std::pair<std::string, std::string>> files = {
      {"RobotA", {"/config/robots/robot_a.urdf", "tool0_a"}},
      {"RobotB", {"/config/robots/robot_b.urdf", "tool0_left"}},
      {"Arm7", {"/test/data/urdf/arm7.urdf", "tool0"}}};
  const std::string path = TANDEM_SOURCE_DIR + files.at(name).first;
  auto c = std::make_unique<Case>();
  pinocchio::urdf::buildModel(path, c->model);
  c->data = std::make_unique<pinocchio::Data>(c->model);

  // Tandem's state, drawn exactly as bench_dynamics.cpp does.
  const std::vector<std::string> names = tandem_joint_order(path);
  const int n = static_cast<int>(names.size());
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::VectorXd q = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  const Eigen::VectorXd qd = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  const Eigen::VectorXd qdd = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
  const Eigen::VectorXd tau = Eigen::VectorXd::NullaryExpr(n, [&] { return 10.0 * u(rng); });

  // Map it to Pinocchio by joint name.
  const pinocchio::Model& m = c->model;
  if (m.nv != n)
    throw std::runtime_error(path + ": Pinocchio has nv = " + std::to_string(m.nv) +
                             ", Tandem's order has " + std::to_string(n) + " joints");
  c->q = pinocchio::neutral(m);
  c->v.setZero(m.nv);
  c->a.setZero(m.nv);
  c->tau.setZero(m.nv);
  std::vector<bool> seen(static_cast<size_t>(m.nv), false);
  for (int i = 0; i < n; ++i) {
    if (!m.existJointName(names[i]))
      throw std::runtime_error(path + ": Pinocchio has no joint '" + names[i] +
                               "' (planar joints are not mapped)");
    const auto& jm = m.joints[m.getJointId(names[i])];
    const int iq = jm.idx_q(), iv = jm.idx_v();
    if (jm.nv() != 1 || seen[static_cast<size_t>(iv)])
      throw std::runtime_error(path + ": joint '" + names[i] + "' is not a 1-DOF joint");
    seen[static_cast<size_t>(iv)] = true;
    if (jm.nq() == 1) {
      c->q[iq] = q[i];
    } else if (jm.nq() == 2) {  // continuous: (cos, sin)
      c->q[iq] = std::cos(q[i]);
      c->q[iq + 1] = std::sin(q[i]);
    } else {
      throw std::runtime_error(path + ": joint '" + names[i] +
                               "' has nq = " + std::to_string(jm.nq()));
    }
    c->v[iv] = qd[i];
    c->a[iv] = qdd[i];
    c->tau[iv] = tau[i];
  }

  const std::string& frame = files.at(name).second;
  if (!m.existFrame(frame)) throw std::runtime_error(path + ": no frame '" + frame + "'");
  c->frame = m.getFrameId(frame);
  c->J.setZero(6, m.nv);  // computeFrameJacobian writes only the columns of the frame's support
  return *cases.emplace(name, std::move(c)).first->second;
}

void BM_FramePlacement(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    pinocchio::forwardKinematics(c.model, *c.data, c.q);
    benchmark::DoNotOptimize(pinocchio::updateFramePlacement(c.model, *c.data, c.frame));
  }
}
// Pinocchio's one-call frame Jacobian: forward kinematics along the frame's support, then the
// Jacobian (Tandem runs the full forward kinematics first; on the single arms they coincide).
void BM_FrameJacobian(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    pinocchio::computeFrameJacobian(c.model, *c.data, c.q, c.frame, pinocchio::LOCAL_WORLD_ALIGNED,
                                    c.J);
    benchmark::DoNotOptimize(c.J.data());
    benchmark::ClobberMemory();
  }
}
void BM_Rnea(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state)
    benchmark::DoNotOptimize(pinocchio::rnea(c.model, *c.data, c.q, c.v, c.a).data());
}
void BM_Aba(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state)
    benchmark::DoNotOptimize(pinocchio::aba(c.model, *c.data, c.q, c.v, c.tau).data());
}
// Upper triangle of M only (Pinocchio's crba does not fill the lower one).
void BM_Crba(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) benchmark::DoNotOptimize(pinocchio::crba(c.model, *c.data, c.q).data());
}
void BM_RneaDerivatives(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    pinocchio::computeRNEADerivatives(c.model, *c.data, c.q, c.v, c.a);
    benchmark::DoNotOptimize(c.data->dtau_dq.data());
    benchmark::ClobberMemory();
  }
}
void BM_AbaDerivatives(benchmark::State& state, const std::string& name) {
  Case& c = get_case(name);
  for (auto _ : state) {
    pinocchio::computeABADerivatives(c.model, *c.data, c.q, c.v, c.tau);
    benchmark::DoNotOptimize(c.data->ddq_dq.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

#define TANDEM_BENCH_ALL(NAME)                                                                     \
  BENCHMARK_CAPTURE(BM_FramePlacement, NAME, std::string(#NAME))->Name(#NAME "/FramePlacement");   \
  BENCHMARK_CAPTURE(BM_FrameJacobian, NAME, std::string(#NAME))->Name(#NAME "/FrameJacobian");     \
  BENCHMARK_CAPTURE(BM_Rnea, NAME, std::string(#NAME))->Name(#NAME "/Rnea");                       \
  BENCHMARK_CAPTURE(BM_Aba, NAME, std::string(#NAME))->Name(#NAME "/Aba");                         \
  BENCHMARK_CAPTURE(BM_Crba, NAME, std::string(#NAME))->Name(#NAME "/Crba");                       \
  BENCHMARK_CAPTURE(BM_RneaDerivatives, NAME, std::string(#NAME))->Name(#NAME "/RneaDerivatives"); \
  BENCHMARK_CAPTURE(BM_AbaDerivatives, NAME, std::string(#NAME))->Name(#NAME "/AbaDerivatives");

TANDEM_BENCH_ALL(RobotA)
TANDEM_BENCH_ALL(RobotB)
TANDEM_BENCH_ALL(Arm7)

BENCHMARK_MAIN();
