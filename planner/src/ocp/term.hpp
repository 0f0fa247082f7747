#pragma once
// The parts of an OCP transcription, in the spirit of Crocoddyl's residual models: each cost or
// constraint is one Term that declares its rows and its Jacobian and Hessian sparsity once, and
// evaluates into data it made when it was built. The driver (CollocationNlp) stacks the terms
// for Ipopt and, in debug builds and in the tests, checks that each writes exactly what it
// declared (Entries).
#include <Eigen/Core>
#include <IpTNLP.hpp>
#include <algorithm>
#include <string>
#include <vector>

#include "ocp/layout.hpp"
#include "tandem/dynamics/workspace.hpp"
#include "tandem/planner/ocp.hpp"

namespace tandem::planner::internal {

using Ipopt::Index;
using Ipopt::Number;

/// Declared entries of a Jacobian (row, column) or of a Hessian's lower triangle.
struct Sparsity {
  std::vector<Index> rows, cols;
  void add(Index row, Index col) {
    rows.push_back(row);
    cols.push_back(col);
  }
  /// Lower triangle: (max, min).
  void add_lower(Index a, Index b) { add(std::max(a, b), std::min(a, b)); }
  size_t size() const { return rows.size(); }
};

/// Where a term writes its entries, in the order it declared them. Checking (debug builds, the
/// tests), each entry's row and column are compared with the declaration.
class Entries {
 public:
  Entries(Number* values, const Sparsity* declared, bool check)
      : values_(values), declared_(declared), check_(check) {}
  void put(Index row, Index col, Number value) {
    if (check_) expect(row, col);
    values_[next_++] = value;
  }
  /// A Hessian entry, of the lower triangle.
  void put_lower(Index a, Index b, Number value) { put(std::max(a, b), std::min(a, b), value); }
  Index next() const { return next_; }
  /// Before a term writes: its name (for the check's message) and where its entries begin.
  void begin(const std::string* term, Index first) {
    term_ = term;
    next_ = first;
  }

 private:
  void expect(Index row, Index col) const;  // throws std::logic_error naming the term
  Number* values_;
  const Sparsity* declared_;
  bool check_;
  const std::string* term_ = nullptr;
  Index next_ = 0;
};

/// The robots' kinematics at one knot, shared by the terms: forward kinematics of the knot's
/// positions into each robot's workspace.
class Kinematics {
 public:
  Kinematics(const std::vector<OcpRobot>& robots, const Layout& layout);
  /// False on a non-finite iterate.
  bool set_robot(const Number* x, size_t r, int k);
  bool set(const Number* x, int k);
  const std::vector<OcpRobot>& robots() const { return robots_; }
  const dynamics::Model& model(size_t r) const { return *robots_[r].robot->model; }
  dynamics::Workspace& ws(size_t r) { return ws_[r]; }
  const Layout& layout() const { return layout_; }

 private:
  const std::vector<OcpRobot>& robots_;
  const Layout& layout_;
  std::vector<dynamics::Workspace> ws_;
};

/// The Lagrangian Hessian of one knot's positions: one dense block per robot and one coupling
/// block d^2 / dq_rb dq_ra per pair of robots ra < rb. Terms of the knot's kinematics add here;
/// the driver emits it.
class KnotHessian {
 public:
  explicit KnotHessian(const Layout& layout);
  Eigen::MatrixXd& block(size_t r) { return block_[r]; }
  Eigen::MatrixXd& coupling(size_t ra, size_t rb);
  void zero();
  /// Lower triangles of the blocks, then the couplings column-major, at knot k.
  static void declare(const Layout& layout, int k, Sparsity& s);
  void emit(Entries& e, int k) const;

 private:
  const Layout& layout_;
  std::vector<Eigen::MatrixXd> block_, coupling_;
};

/// One cost or constraint of the OCP. A constraint has rows (value, Jacobian, bounds); a cost
/// has a value and gradient. Both may add to the Lagrangian Hessian: entries of their own
/// (declare_hessian, hessian), or the dense blocks of knots (hessian_knots, knot_hessian: the
/// kinematics of the knot are in place), weighted by obj_factor (costs) or the rows' multipliers.
class Term {
 public:
  explicit Term(std::string name) : name_(std::move(name)) {}
  virtual ~Term() = default;
  Term(const Term&) = delete;
  Term& operator=(const Term&) = delete;
  const std::string& name() const { return name_; }

  virtual void declare_rows(std::vector<Index>& /*rows*/) const {}
  /// Bounds of its rows: equalities unless said otherwise.
  virtual void bounds(Number* g_l, Number* g_u) const;
  virtual bool value(const Number* /*x*/, Number* /*g*/) { return true; }
  virtual void declare_jacobian(Sparsity& /*s*/) const {}
  virtual bool jacobian(const Number* /*x*/, Entries& /*e*/) { return true; }

  /// Adds the cost to f.
  virtual bool cost(const Number* /*x*/, double& /*f*/) { return true; }
  virtual void add_gradient(const Number* /*x*/, Number* /*grad*/) {}

  virtual void declare_hessian(Sparsity& /*s*/) const {}
  virtual bool hessian(const Number* /*x*/, double /*obj_factor*/, const Number* /*lambda*/,
                       Entries& /*e*/) {
    return true;
  }
  virtual void hessian_knots(std::vector<int>& /*knots*/) const {}
  virtual void knot_hessian(int /*k*/, double /*obj_factor*/, const Number* /*lambda*/,
                            KnotHessian& /*H*/) {}

 private:
  std::string name_;
};

/// Ipopt's infinity: bounds beyond 1e19 are none.
constexpr Number kNoBound = 2e19;

}  // namespace tandem::planner::internal
