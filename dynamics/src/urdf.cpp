#include "tandem/dynamics/urdf.hpp"

#include <console_bridge/console.h>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "tandem/dynamics/error.hpp"

namespace tandem::dynamics {
namespace {

// urdfdom reports why it rejects a file only through console_bridge; collect those lines so the
// exception can say it instead of leaving it on stderr.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      lines += (lines.empty() ? "" : "; ") + text;
  }
  std::string lines;
};

urdf::ModelInterfaceSharedPtr parse_collecting_errors(const std::string& xml,
                                                      const std::string& source) {
  static std::mutex mutex;  // console_bridge's handler is process-global
  std::lock_guard<std::mutex> lock(mutex);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf_model;
  try {
    urdf_model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.lines += (handler.lines.empty() ? "" : "; ") + std::string(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model) {
    throw Error(source + ": not a valid URDF" +
                (handler.lines.empty() ? std::string() : ": " + handler.lines));
  }
  return urdf_model;
}

SE3 to_se3(const urdf::Pose& pose) {
  SE3 T;
  T.p = {pose.position.x, pose.position.y, pose.position.z};
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  T.R = q.normalized().toRotationMatrix();
  return T;
}

constexpr double kInertiaTolerance = 1e-6;  // kg m^2

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Builder {
 public:
  Builder(const urdf::ModelInterface& urdf_model, std::string source)
      : urdf_(urdf_model), source_(std::move(source)) {}

  std::shared_ptr<const Model> build() {
    const auto root = urdf_.getRoot();
    if (!root) throw Error(source_ + ": URDF has no root link");
    // The root is fixed to the world (Tandem models have no floating base); its frame and those
    // fixed to it are world frames.
    visit(*root, -1, SE3::identity());
    return std::make_shared<const Model>(urdf_.getName(), source_, std::move(joints_),
                                         std::move(inertias_), std::move(frames_));
  }

 private:
  void check_inertial(const urdf::Link& link) const {
    const auto& in = *link.inertial;
    const std::string where = source_ + ": link '" + link.name + "': ";
    if (!std::isfinite(in.mass) || in.mass < 0.0)
      throw Error(where + "mass = " + num(in.mass) + ", expected a finite value >= 0");
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!I.allFinite()) throw Error(where + "inertia has a non-finite entry");
    if (in.mass == 0.0) {
      if (I.norm() != 0.0) throw Error(where + "zero mass but non-zero inertia");
      return;
    }
    // Point masses (zero inertia) are valid, and real URDFs print inertias with a few digits, so
    // a principal moment may be a rounding error below zero: allow kInertiaTolerance.
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (e.minCoeff() < -kInertiaTolerance)
      throw Error(where + "inertia is not positive definite (smallest principal moment " +
                  num(e.minCoeff()) + " kg m^2)");
    if (e[0] + e[1] < e[2] - kInertiaTolerance || e[0] + e[2] < e[1] - kInertiaTolerance ||
        e[1] + e[2] < e[0] - kInertiaTolerance)
      throw Error(where + "principal moments " + num(e[0]) + ", " + num(e[1]) + ", " + num(e[2]) +
                  " kg m^2 violate the triangle inequality");
  }

  Inertia inertia_of(const urdf::Link& link) const {
    if (!link.inertial) return {};
    check_inertial(link);
    const auto& in = *link.inertial;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const SE3 T = to_se3(in.origin);  // link frame -> inertial frame
    return {in.mass, T.p, T.R * I * T.R.transpose()};
  }

  // Visits `link`, rigidly attached to `body` with body frame -> link frame `T`.
  void visit(const urdf::Link& link, int body, const SE3& T) {
    frames_.push_back({link.name, body, T});
    if (body < 0) {
      // Fixed to the world: the inertia never enters the dynamics, so it is not checked either.
      for (const auto& child_joint : link.child_joints) add_joint(*child_joint, body, T);
      return;
    }
    const Inertia I = inertia_of(link);
    if (I.mass > 0.0) {
      auto& acc = inertias_[static_cast<size_t>(body)];
      acc = acc + I.transformed(T);
    }
    for (const auto& child_joint : link.child_joints) add_joint(*child_joint, body, T);
  }

  int push_joint(Joint j) {
    joints_.push_back(std::move(j));
    inertias_.emplace_back();
    return static_cast<int>(joints_.size()) - 1;
  }

  void add_joint(const urdf::Joint& uj, int body, const SE3& T_body_link) {
    const std::string where = source_ + ": joint '" + uj.name + "': ";
    const auto child = urdf_.getLink(uj.child_link_name);
    if (!child) throw Error(where + "child link '" + uj.child_link_name + "' not found");
    if (uj.mimic) throw Error(where + "mimic joints are not supported");
    const SE3 placement = T_body_link * to_se3(uj.parent_to_joint_origin_transform);
    Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);

    switch (uj.type) {
      case urdf::Joint::FIXED:
        visit(*child, body, placement);
        return;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC: {
        if (!axis.allFinite() || axis.norm() < 1e-12) throw Error(where + "axis has zero length");
        Joint j;
        j.name = uj.name;
        j.type = uj.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
        j.parent = body;
        j.placement = placement;
        j.axis = axis.normalized();
        j.continuous = uj.type == urdf::Joint::CONTINUOUS;
        if (uj.limits) {
          if (!j.continuous) {
            if (!(uj.limits->lower <= uj.limits->upper))
              throw Error(where + "limit lower = " + num(uj.limits->lower) +
                          " > upper = " + num(uj.limits->upper));
            j.lower = uj.limits->lower;
            j.upper = uj.limits->upper;
          }
          if (uj.limits->velocity < 0.0 || uj.limits->effort < 0.0)
            throw Error(where + "negative velocity or effort limit");
          j.velocity_limit = uj.limits->velocity;
          j.effort_limit = uj.limits->effort;
        } else if (!j.continuous) {
          throw Error(where + "a " +
                      std::string(j.type == JointType::kPrismatic ? "prismatic" : "revolute") +
                      " joint needs a <limit> element");
        }
        const int b = push_joint(std::move(j));
        visit(*child, b, SE3::identity());
        return;
      }
      case urdf::Joint::PLANAR: {
        // x, y translate in the plane normal to the axis, yaw turns about it (the paper's
        // omnidirectional platform).
        if (!axis.allFinite() || axis.norm() < 1e-12) throw Error(where + "axis has zero length");
        const Eigen::Vector3d n = axis.normalized();
        const Eigen::Vector3d helper =
            std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d t1 = (helper - helper.dot(n) * n).normalized();
        const Eigen::Vector3d t2 = n.cross(t1);
        const Eigen::Vector3d axes[3] = {t1, t2, n};
        const char* suffix[3] = {"_x", "_y", "_yaw"};
        int parent = body;
        for (int k = 0; k < 3; ++k) {
          Joint j;
          j.name = uj.name + suffix[k];
          j.type = k < 2 ? JointType::kPrismatic : JointType::kRevolute;
          j.parent = parent;
          j.placement = k == 0 ? placement : SE3::identity();
          j.axis = axes[k];
          j.continuous = k == 2;
          if (uj.limits) {
            j.velocity_limit = uj.limits->velocity;
            j.effort_limit = uj.limits->effort;
          }
          parent = push_joint(std::move(j));
        }
        visit(*child, parent, SE3::identity());
        return;
      }
      case urdf::Joint::FLOATING:
        throw Error(where +
                    "floating joints are not supported (Tandem models are fixed to "
                    "the world; model a mobile base as a planar joint or x/y/yaw joints)");
      default:
        throw Error(where + "unknown joint type");
    }
  }

  const urdf::ModelInterface& urdf_;
  std::string source_;
  std::vector<Joint> joints_;
  std::vector<Inertia> inertias_;
  std::vector<Frame> frames_;
};

}  // namespace

std::shared_ptr<const Model> build_model_from_urdf_string(const std::string& xml,
                                                          const std::string& source) {
  const auto urdf_model = parse_collecting_errors(xml, source);
  return Builder(*urdf_model, source).build();
}

std::shared_ptr<const Model> build_model_from_urdf_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open URDF file");
  std::stringstream text;
  text << in.rdbuf();
  return build_model_from_urdf_string(text.str(), path);
}

}  // namespace tandem::dynamics
