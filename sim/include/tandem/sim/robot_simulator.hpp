#pragma once
// One mock robot: a computed-torque (RNEA) + PD controller tracks a planned trajectory, its
// torques saturate at the URDF effort limits and are held over each control period, and the
// forward dynamics (ABA, every joint torque-driven, a payload's weight at the TCPs) are
// integrated by SUNDIALS CVODE. The controller's model knows no payload, as a real one would not.
#include <string>
#include <vector>

#include "tandem/description/robot.hpp"
#include "tandem/planner/ocp.hpp"
#include "tandem/planner/shooting_integrator.hpp"

namespace tandem::sim {

struct SimulatorSettings {
  double control_period = 1e-3;  ///< s: torques are held constant between control ticks
  /// PD gains on the tracking error, per unit of acceleration: 400 / s^2 and 40 / s are a
  /// critically damped 20 rad/s loop, well inside a 1 kHz control rate.
  double kp = 400.0;
  double kd = 40.0;
  double payload_mass = 0.0;  ///< kg in the plant only, its weight shared equally by the TCPs
  planner::ShootingSettings integrator = [] {
    planner::ShootingSettings s;
    s.sensitivities = false;
    return s;
  }();
};

/// Empty when robot `index` of `plan` can be tracked by a robot of nv joints; otherwise why not
/// (sizes, non-finite values, knot times not increasing).
std::string check_plan(const planner::OcpSolution& plan, size_t index, int nv);

/// Simulates one robot. Not copyable (it owns a CVODE integrator); step() allocates nothing.
class RobotSimulator {
 public:
  /// Starts at rest at q0 (size nv, within the limits) at time 0, holding q0. Throws
  /// tandem::Error naming the robot for a bad start or bad settings.
  RobotSimulator(const description::RobotDescription& robot, const Eigen::VectorXd& q0,
                 const SimulatorSettings& settings = {});

  /// Tracks robot `index` of `plan` (knot times relative to `start_time`, s of simulation
  /// time) from start_time on: until then the plans in force and pending go on (without one, the
  /// plan's first knot is held); after its end it holds the last knot. The newest plan decides
  /// from its start on: pending plans that start at or after it are dropped, those before it
  /// stay (the planner made it from them: a re-solve starting later than one still pending).
  /// Returns an empty string, or why the plan was refused (sizes, non-finite values, knot times not
  /// increasing), in which case the previous reference stays.
  std::string set_trajectory(const planner::OcpSolution& plan, size_t index, double start_time);
  /// Holds the current position from now on.
  void hold();

  /// Advances by one control period. False, with message(), if CVODE failed; the state is then
  /// left at the last good one.
  bool step();

  /// Adds dqd to the velocities at once: a disturbance impulse.
  void add_velocity(const Eigen::VectorXd& dqd);

  double time() const { return time_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  const Eigen::VectorXd& tau() const { return tau_; }  ///< applied (saturated) torques
  const std::string& message() const { return message_; }

 private:
  // The reference at time t into q_ref_, qd_ref_, qdd_ref_.
  void reference(double t);

  const description::RobotDescription& robot_;
  SimulatorSettings settings_;
  dynamics::Workspace ws_;
  planner::ShootingIntegrator integrator_;
  std::vector<dynamics::FrameWrench> payload_;
  planner::OcpSolution plan_;  ///< one robot; empty: hold hold_
  double plan_start_ = 0.0;
  struct Pending {
    planner::OcpSolution plan;
    double start;
  };
  std::vector<Pending> pending_;  ///< plans that take over at their starts, by start
  Eigen::VectorXd hold_;
  double time_ = 0.0;
  Eigen::VectorXd q_, qd_, tau_, x_, q_ref_, qd_ref_, qdd_ref_, command_;
  std::string message_;
};

}  // namespace tandem::sim
