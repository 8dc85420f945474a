// gaitopt HZD core: the stall guard of warm starts at a new command, an Ipopt iteration
// callback (CasADi Callback) that stops a solve whose constraint violation does not move.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <casadi/casadi.hpp>

namespace hzd {

/// Stops the solve (the callback returns 1: Ipopt ends with User_Requested_Stop) when the
/// constraint violation v = max_i max(lbg_i - g_i, g_i - ubg_i, 0) changes by less than
/// `rel` (relative) over three consecutive iterations among the first `window` + 1 calls
/// (iteration 0 included), while v > `floor`. Measured on the humanoid's two-domain warm
/// starts at mu = 1e-7: such a start takes steps of ~1e-3 with 9-16 line-search trials and
/// may end in a restoration phase (up to 693 iterations); GaitProblem then restarts it with
/// a larger mu (GaitOptions::warm_retry_mu_init).
///
/// Inputs: Nlpsol's outputs x (dim nx), f, g (dim ng), lam_x (dim nx), lam_g (dim ng),
/// lam_p (dim np); lbg, ubg: dim ng, the bounds the solver is given. Output: 0 or 1.
class StallGuard : public casadi::Callback {
 public:
  StallGuard(const std::string& name, int nx, int ng, int np, std::vector<double> lbg,
             std::vector<double> ubg, double floor, double rel = 0.01, int window = 12)
      : nx_(nx), ng_(ng), np_(np), lbg_(std::move(lbg)), ubg_(std::move(ubg)),
        floor_(floor), rel_(rel), window_(window) {
    construct(name, casadi::Dict());
  }
  /// Forget the previous solve; call before each.
  void reset() {
    viol_.clear();
    stalled_ = false;
  }
  bool stalled() const { return stalled_; }
  /// Violations seen since reset(), one per iteration.
  const std::vector<double>& history() const { return viol_; }

  casadi_int get_n_in() override { return casadi::nlpsol_n_out(); }
  casadi_int get_n_out() override { return 1; }
  std::string get_name_in(casadi_int i) override { return casadi::nlpsol_out(i); }
  std::string get_name_out(casadi_int) override { return "stop"; }
  casadi::Sparsity get_sparsity_in(casadi_int i) override {
    const std::string n = casadi::nlpsol_out(i);
    if (n == "f") return casadi::Sparsity::scalar();
    if (n == "x" || n == "lam_x") return casadi::Sparsity::dense(nx_);
    if (n == "g" || n == "lam_g") return casadi::Sparsity::dense(ng_);
    if (n == "lam_p") return casadi::Sparsity::dense(np_);
    return casadi::Sparsity(0, 0);
  }
  std::vector<casadi::DM> eval(const std::vector<casadi::DM>& arg) const override {
    const std::vector<double> g = arg.at(2).get_elements();
    double v = 0.0;
    for (int i = 0; i < ng_; ++i) v = std::max({v, lbg_[i] - g[i], g[i] - ubg_[i]});
    viol_.push_back(v);
    const int k = static_cast<int>(viol_.size());
    if (k >= 4 && k <= window_ + 1 && v > floor_) {
      bool flat = true;
      for (int j = k - 3; j < k; ++j)
        flat = flat && std::abs(viol_[j] - viol_[j - 1]) <= rel_ * viol_[j - 1];
      stalled_ = stalled_ || flat;
    }
    return {casadi::DM(stalled_ ? 1.0 : 0.0)};
  }

 private:
  int nx_, ng_, np_;
  std::vector<double> lbg_, ubg_;
  double floor_, rel_;
  int window_;
  mutable std::vector<double> viol_;
  mutable bool stalled_ = false;
};

}  // namespace hzd
