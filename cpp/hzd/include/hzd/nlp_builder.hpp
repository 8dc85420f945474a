// gaitopt HZD core: a small bookkeeping layer over a CasADi NLP: named, scaled variable
// blocks with bounds, and named constraint blocks with bounds, so that initial points
// are set and results read by name, and the worst constraint can be reported by name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <casadi/casadi.hpp>

namespace hzd {

class NlpBuilder {
 public:
  struct Block {
    std::string name;
    int offset = 0, rows = 0, cols = 0;
    int size() const { return rows * cols; }
  };

  /// Add a rows x cols variable block. lb, ub, scale: per row (dim rows), repeated over
  /// columns. The NLP variable is x_s = x / scale; returns x (unscaled, rows x cols).
  casadi::MX variable(const std::string& name, int rows, int cols, const Eigen::VectorXd& lb,
                      const Eigen::VectorXd& ub, const Eigen::VectorXd& scale);
  /// Add constraint lb <= g <= ub, given to the solver as lb/scale <= g/scale <= ub/scale
  /// (g any shape, flattened column-major).
  void constraint(const std::string& name, const casadi::MX& g, double lb, double ub,
                  double scale = 1.0);
  void equality(const std::string& name, const casadi::MX& g, double scale = 1.0) {
    constraint(name, g, 0.0, 0.0, scale);
  }

  casadi::MX x() const { return casadi::MX::vertcat(xs_); }
  casadi::MX g() const { return casadi::MX::vertcat(gs_); }
  int nx() const { return nx_; }
  int ng() const { return ng_; }
  const std::vector<double>& lbx() const { return lbx_; }
  const std::vector<double>& ubx() const { return ubx_; }
  const std::vector<double>& lbg() const { return lbg_; }
  const std::vector<double>& ubg() const { return ubg_; }
  bool hasVariable(const std::string& name) const { return vars_.count(name) > 0; }
  /// Variable blocks by name; constraint blocks in the order of g (offsets into g).
  const std::map<std::string, Block>& variableBlocks() const { return vars_; }
  const std::vector<Block>& constraintBlocks() const { return cons_; }

  /// Write an unscaled value (rows x cols) of a block into a scaled NLP point (dim nx).
  void set(std::vector<double>& x, const std::string& name, const Eigen::MatrixXd& value) const;
  /// Read a block (unscaled, rows x cols) from a scaled NLP point.
  Eigen::MatrixXd get(const std::vector<double>& x, const std::string& name) const;
  /// Clip a point into the variable bounds.
  void clip(std::vector<double>& x) const;

  /// Worst violation of variable bounds and constraint bounds at (x, g), both scaled.
  /// Returns the violation and names it "block[row,col]" or "block[i]".
  std::pair<double, std::string> worstViolation(const std::vector<double>& x,
                                                const std::vector<double>& g) const;

 private:
  std::vector<casadi::MX> xs_, gs_;
  std::vector<double> lbx_, ubx_, scale_, lbg_, ubg_;
  std::map<std::string, Block> vars_;
  std::vector<Block> cons_;
  int nx_ = 0, ng_ = 0;
};

}  // namespace hzd
