#include "tandem/sim/robot_simulator.hpp"

#include <algorithm>
#include <cmath>

#include "tandem/dynamics/check.hpp"
#include "tandem/dynamics/error.hpp"
#include "tandem/dynamics/rnea.hpp"
#include "tandem/planner/verification.hpp"

namespace tandem::sim {
namespace {

// All joints torque-driven: the plant is a robot, not the planner's integrator chain.
dynamics::HybridSplit torque_driven(const dynamics::Model& model) {
  return dynamics::HybridSplit(model, {});
}

}  // namespace

RobotSimulator::RobotSimulator(const description::RobotDescription& robot,
                               const Eigen::VectorXd& q0, const SimulatorSettings& settings)
    : robot_(robot),
      settings_(settings),
      ws_(*robot.model),
      integrator_(robot.model, torque_driven(*robot.model), settings.integrator) {
  const auto& model = *robot.model;
  const std::string name = "simulator of robot '" + robot.name + "': ";
  if (q0.size() != model.nv())
    throw Error(name + "start has " + std::to_string(q0.size()) + " positions, expected " +
                std::to_string(model.nv()));
  for (int j = 0; j < model.nv(); ++j)
    if (!std::isfinite(q0[j]) || q0[j] < model.joint(j).lower || q0[j] > model.joint(j).upper)
      throw Error(name + "start of joint '" + model.joint(j).name + "' is outside its limits");
  if (!(settings.control_period > 0.0) || !std::isfinite(settings.control_period) ||
      !(settings.kp >= 0.0) || !(settings.kd >= 0.0) || !(settings.payload_mass >= 0.0))
    throw Error(name + "control_period must be > 0 and kp, kd, payload_mass >= 0");
  for (int f : robot.tcp_frames) {
    dynamics::FrameWrench w;
    w.frame = f;
    w.wrench.head<3>() =
        settings.payload_mass / static_cast<double>(robot.tcp_frames.size()) * model.gravity();
    payload_.push_back(w);
  }
  if (settings.payload_mass == 0.0) payload_.clear();
  q_ = hold_ = q0;
  qd_ = tau_ = q_ref_ = qd_ref_ = qdd_ref_ = command_ = Eigen::VectorXd::Zero(model.nv());
  x_ = Eigen::VectorXd::Zero(2 * model.nv());
}

std::string check_plan(const planner::OcpSolution& plan, size_t index, int nv) {
  const Eigen::Index knots = plan.times.size();
  if (index >= plan.q.size() || index >= plan.qd.size() || index >= plan.qdd.size())
    return "the plan has no robot " + std::to_string(index);
  const auto &Q = plan.q[index], &V = plan.qd[index], &A = plan.qdd[index];
  if (knots < 2 || Q.rows() != knots || V.rows() != knots || A.rows() != knots || Q.cols() != nv ||
      V.cols() != nv || A.cols() != nv)
    return "the plan's sizes do not match the robot (" + std::to_string(nv) +
           " joints, at least 2 knots)";
  if (!Q.allFinite() || !V.allFinite() || !A.allFinite() || !plan.times.allFinite())
    return "the plan has non-finite values";
  for (Eigen::Index k = 0; k + 1 < knots; ++k)
    if (!(plan.times[k + 1] > plan.times[k])) return "the plan's knot times do not increase";
  return "";
}

std::string RobotSimulator::set_trajectory(const planner::OcpSolution& plan, size_t index,
                                           double start_time) {
  std::string error = check_plan(plan, index, robot_.model->nv());
  if (error.empty() && !std::isfinite(start_time)) error = "the plan's start time is not finite";
  if (!error.empty()) return "robot '" + robot_.name + "': " + error;
  const Eigen::Index knots = plan.times.size();
  const auto &Q = plan.q[index], &V = plan.qd[index], &A = plan.qdd[index];
  while (!pending_.empty() && pending_.back().start >= start_time) pending_.pop_back();
  // A plan that starts later takes over when it starts: until then the one in force goes on.
  const bool later = start_time > time_ && !plan_.q.empty();
  if (later) pending_.push_back({{}, start_time});
  planner::OcpSolution& into = later ? pending_.back().plan : plan_;
  into = planner::OcpSolution();
  into.times = plan.times;
  into.t_opt = plan.times[knots - 1];
  into.q = {Q};
  into.qd = {V};
  into.qdd = {A};
  if (index < plan.qdd_mid.size()) into.qdd_mid = {plan.qdd_mid[index]};
  if (!later) plan_start_ = start_time;
  return "";
}

void RobotSimulator::hold() {
  plan_ = planner::OcpSolution();
  pending_.clear();
  hold_ = q_;
}

void RobotSimulator::reference(double t) {
  // Moves, no allocation: the vector keeps its capacity.
  size_t due = 0;
  while (due < pending_.size() && t >= pending_[due].start) ++due;
  if (due > 0) {
    std::swap(plan_, pending_[due - 1].plan);
    plan_start_ = pending_[due - 1].start;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(due));
  }
  if (plan_.q.empty()) {
    q_ref_ = hold_;
    qd_ref_.setZero();
    qdd_ref_.setZero();
    return;
  }
  const double tau = t - plan_start_;
  if (tau <= 0.0 || tau >= plan_.t_opt) {
    // Before the plan its first knot, after it its last, at rest.
    q_ref_ = plan_.q[0].row(tau <= 0.0 ? 0 : plan_.q[0].rows() - 1).transpose();
    qd_ref_.setZero();
    qdd_ref_.setZero();
    return;
  }
  planner::interpolate(plan_, 0, tau, q_ref_, qd_ref_, qdd_ref_);
}

bool RobotSimulator::step() {
  const auto& model = *robot_.model;
  reference(time_);
  command_ = qdd_ref_ + settings_.kp * (q_ref_ - q_) + settings_.kd * (qd_ref_ - qd_);
  tau_ = dynamics::rnea(model, ws_, q_, qd_, command_);
  for (int j = 0; j < model.nv(); ++j) {
    const double limit = model.joint(j).effort_limit;
    tau_[j] = std::clamp(tau_[j], -limit, limit);
  }
  x_.head(model.nv()) = q_;
  x_.tail(model.nv()) = qd_;
  if (integrator_.integrate(x_, tau_, settings_.control_period, payload_) !=
      planner::ShootingStatus::kSuccess) {
    message_ = integrator_.message();
    return false;
  }
  q_ = integrator_.x().head(model.nv());
  qd_ = integrator_.x().tail(model.nv());
  time_ += settings_.control_period;
  return true;
}

void RobotSimulator::add_velocity(const Eigen::VectorXd& dqd) {
  check_size("RobotSimulator::add_velocity", "dqd", dqd.size(), qd_.size());
  qd_ += dqd;
}

}  // namespace tandem::sim
