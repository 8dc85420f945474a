#include "hzd/nlp_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hzd {

casadi::MX NlpBuilder::variable(const std::string& name, int rows, int cols,
                                const Eigen::VectorXd& lb, const Eigen::VectorXd& ub,
                                const Eigen::VectorXd& scale) {
  if (vars_.count(name)) throw std::logic_error("NlpBuilder: duplicate variable " + name);
  if (lb.size() != rows || ub.size() != rows || scale.size() != rows)
    throw std::logic_error("NlpBuilder: bounds of " + name + " must have one entry per row");
  casadi::MX xs = casadi::MX::sym(name, rows * cols);
  std::vector<double> sc;
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) {
      lbx_.push_back(lb[r] / scale[r]);
      ubx_.push_back(ub[r] / scale[r]);
      scale_.push_back(scale[r]);
      sc.push_back(scale[r]);
    }
  vars_[name] = Block{name, nx_, rows, cols};
  nx_ += rows * cols;
  xs_.push_back(xs);
  return casadi::MX::reshape(casadi::MX(casadi::DM(sc)) * xs, rows, cols);
}

void NlpBuilder::constraint(const std::string& name, const casadi::MX& g, double lb, double ub,
                            double scale) {
  const int n = static_cast<int>(g.numel());
  if (n == 0) return;
  gs_.push_back(casadi::MX::vec(g) / scale);
  lbg_.insert(lbg_.end(), n, lb / scale);
  ubg_.insert(ubg_.end(), n, ub / scale);
  cons_.push_back(Block{name, ng_, static_cast<int>(g.size1()), static_cast<int>(g.size2())});
  ng_ += n;
}

void NlpBuilder::set(std::vector<double>& x, const std::string& name,
                     const Eigen::MatrixXd& value) const {
  const auto& b = vars_.at(name);
  if (value.rows() != b.rows || value.cols() != b.cols)
    throw std::logic_error("NlpBuilder::set: wrong shape for " + name);
  for (int c = 0; c < b.cols; ++c)
    for (int r = 0; r < b.rows; ++r) {
      const int i = b.offset + c * b.rows + r;
      x[i] = value(r, c) / scale_[i];
    }
}

Eigen::MatrixXd NlpBuilder::get(const std::vector<double>& x, const std::string& name) const {
  const auto& b = vars_.at(name);
  Eigen::MatrixXd out(b.rows, b.cols);
  for (int c = 0; c < b.cols; ++c)
    for (int r = 0; r < b.rows; ++r) {
      const int i = b.offset + c * b.rows + r;
      out(r, c) = x[i] * scale_[i];
    }
  return out;
}

void NlpBuilder::clip(std::vector<double>& x) const {
  for (int i = 0; i < nx_; ++i) x[i] = std::min(std::max(x[i], lbx_[i]), ubx_[i]);
}

std::pair<double, std::string> NlpBuilder::worstViolation(const std::vector<double>& x,
                                                          const std::vector<double>& g) const {
  double worst = 0.0;
  std::string name = "none";
  auto describe = [](const Block& b, int k) {
    if (b.cols > 1)
      return b.name + "[" + std::to_string(k % b.rows) + "," + std::to_string(k / b.rows) + "]";
    return b.name + "[" + std::to_string(k) + "]";
  };
  for (const auto& [n, b] : vars_)
    for (int k = 0; k < b.size(); ++k) {
      const int i = b.offset + k;
      const double v = std::max({lbx_[i] - x[i], x[i] - ubx_[i], 0.0});
      if (v > worst) worst = v, name = describe(b, k) + " (bound)";
    }
  for (const auto& b : cons_)
    for (int k = 0; k < b.size(); ++k) {
      const int i = b.offset + k;
      const double v = std::max({lbg_[i] - g[i], g[i] - ubg_[i], 0.0});
      if (!std::isfinite(g[i])) return {INFINITY, describe(b, k) + " (not finite)"};
      if (v > worst) worst = v, name = describe(b, k);
    }
  return {worst, name};
}

}  // namespace hzd
