#include "hzd/gait/initial_point.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <pinocchio/multibody/data.hpp>

#include "hzd/bezier.hpp"
#include "hzd/dynamics.hpp"
#include "hzd/impact.hpp"

namespace hzd::gait {

using casadi::DM;

Eigen::MatrixXd resample(const Eigen::VectorXd& t, const Eigen::MatrixXd& m,
                         const std::vector<double>& f) {
  const int K = static_cast<int>(t.size()), N = static_cast<int>(f.size());
  Eigen::MatrixXd out(N, m.cols());
  const double t0 = t[0], t1 = t[K - 1];
  for (int k = 0; k < N; ++k) {
    const double s = t0 + (t1 - t0) * f[k];
    int j = 0;
    while (j < K - 2 && t[j + 1] < s) ++j;
    const double w = (t[j + 1] > t[j]) ? std::clamp((s - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0) : 0.0;
    out.row(k) = (1.0 - w) * m.row(j) + w * m.row(j + 1);
  }
  return out;
}

namespace {

/// theta of domain d at configuration q (dim nq).
double phaseAt(const DomainSpec& d, const Eigen::VectorXd& q) {
  const std::vector<double> qv(q.data(), q.data() + q.size());
  return d.phase(std::vector<DM>{DM(qv)})[0].get_elements()[0];
}

}  // namespace

std::vector<double> initialPoint(const Context& ctx, const VariantModel& var, const GaitCommand& c,
                                 const std::vector<DomainGuess>& guess,
                                 const Eigen::VectorXd& standing) {
  const GaitOptions& opt = ctx.opt;
  const RobotModel& robot = ctx.robot;
  const int N = opt.nodes, M = opt.degree;
  const int nq = robot.nq(), nv = robot.nv(), nu = robot.nu();
  const bool hs = opt.collocation == Collocation::HermiteSimpson;
  const bool state = var.key.statePhase();
  const double dir = var.key.direction < 0 ? -1.0 : 1.0;
  std::vector<double> x(var.nlp.nx(), 0.0);
  const std::vector<double> frac = opt.meshFractions();
  pinocchio::Data data(robot.model);
  const Eigen::MatrixXd B = robot.actuationMatrix();
  const int D = var.key.twoDomain() ? 2 : 1;
  for (int di = 0; di < D; ++di) {
    const DomainSpec& d = var.domains[di];
    const std::string s = std::to_string(di);
    Eigen::MatrixXd q(N, nq), v(N, nv), a(N, nv);
    const auto [t_lo, t_hi] = opt.stepTimeBounds(c.vx, c.vy);  // the command's step window
    double T = 0.5 * (t_lo + t_hi);
    if (static_cast<int>(guess.size()) > di && guess[di].t.size() >= 2) {
      const auto& g = guess[di];
      T = std::clamp(g.t[g.t.size() - 1] - g.t[0], t_lo, t_hi);
      q = resample(g.t, g.q, frac);
      v = resample(g.t, g.v, frac);
      a = resample(g.t, g.a, frac);
    } else {  // standing pose, base gliding at the commanded velocity
      Eigen::VectorXd joints = standing.size() == nu ? standing : Eigen::VectorXd::Zero(nu);
      Eigen::VectorXd q0 = robot.configuration(joints);
      Vector3<double> p;
      Matrix3<double> R;
      framePlacement(robot.model, data, q0, robot.frameId(d.stance_sole), p, R);
      for (int k = 0; k < N; ++k) {
        const double t = T * frac[k];
        q.row(k) = q0.transpose();
        q(k, 0) = c.vx * t - p.x() + di * c.vx * T;
        q(k, 1) = c.vy * t - p.y() * 0.0;
        q(k, 2) = -p.z();
        v.row(k).setZero();
        v(k, 0) = c.vx, v(k, 1) = c.vy;
        a.row(k).setZero();
      }
    }
    var.nlp.set(x, "T" + s, Eigen::MatrixXd::Constant(1, 1, T));
    var.nlp.set(x, "q" + s, q.transpose());
    var.nlp.set(x, "v" + s, v.transpose());
    var.nlp.set(x, "a" + s, a.transpose());
    // Torques and contact wrench that balance the guessed motion: [B J^T] [u; lam] = tau.
    Eigen::MatrixXd U(nu, N), L(6, N);
    for (int k = 0; k < N; ++k) {
      const Eigen::VectorXd qk = q.row(k).transpose(), vk = v.row(k).transpose(),
                            ak = a.row(k).transpose();
      const Eigen::VectorXd tau = inverseDynamics(robot.model, data, qk, vk, ak);
      const Eigen::MatrixXd Js = frameJacobian(robot, qk, d.stance_sole);
      Eigen::MatrixXd K(nv, nu + 6);
      K << B, Js.transpose();
      const Eigen::VectorXd sol = K.colPivHouseholderQr().solve(tau);
      U.col(k) = sol.head(nu);
      L.col(k) = sol.tail(6);
    }
    var.nlp.set(x, "u" + s, U);
    var.nlp.set(x, "lam" + s, L);
    if (hs) {
      Eigen::MatrixXd Am(nv, N - 1), Um(nu, N - 1), Lm(6, N - 1);
      for (int k = 0; k < N - 1; ++k) {
        Am.col(k) = 0.5 * (a.row(k) + a.row(k + 1)).transpose();
        Um.col(k) = 0.5 * (U.col(k) + U.col(k + 1));
        Lm.col(k) = 0.5 * (L.col(k) + L.col(k + 1));
      }
      var.nlp.set(x, "a_mid" + s, Am);
      var.nlp.set(x, "u_mid" + s, Um);
      var.nlp.set(x, "lam_mid" + s, Lm);
    }
    // Bezier coefficients fitted to the guessed outputs over the phase: normalised time,
    // or for a state phase the normalised hip progression of the guess where it is
    // monotonic (a time-phase fit would start the state variant off its own outputs).
    std::vector<double> tau(N);
    for (int k = 0; k < N; ++k) tau[k] = frac[k];
    if (state) {
      std::vector<double> th(N);
      for (int k = 0; k < N; ++k) th[k] = phaseAt(d, q.row(k).transpose());
      bool monotonic = dir * (th[N - 1] - th[0]) >= 0.02;
      for (int k = 1; k < N && monotonic; ++k) monotonic = dir * (th[k] - th[k - 1]) > 0.0;
      if (monotonic)
        for (int k = 0; k < N; ++k) tau[k] = (th[k] - th[0]) / (th[N - 1] - th[0]);
    }
    const int n_out = static_cast<int>(d.out_idx.size());
    Eigen::MatrixXd alpha(n_out * (M + 1), 1);
    for (int i = 0; i < n_out; ++i) {
      std::vector<double> vals(N);
      for (int k = 0; k < N; ++k) vals[k] = q(k, kBaseDofs + d.out_idx[i]);
      const auto coef = fitBezier(tau, vals, M);
      for (int j = 0; j <= M; ++j) alpha(i * (M + 1) + j, 0) = coef[j];
    }
    var.nlp.set(x, "alpha" + s, alpha);
    if (state) {
      Eigen::MatrixXd pth(2, 1);
      pth(0, 0) = phaseAt(d, q.row(0).transpose());
      pth(1, 0) = phaseAt(d, q.row(N - 1).transpose());
      if (std::abs(pth(1, 0) - pth(0, 0)) < 0.02) pth(1, 0) = pth(0, 0) + 0.05 * dir;
      var.nlp.set(x, "phase" + s, pth);
    }
    const auto imp = impactMap(robot, q.row(N - 1).transpose(), v.row(N - 1).transpose(), d.swing_sole);
    var.nlp.set(x, "vplus" + s, imp.v_plus);
    var.nlp.set(x, "impulse" + s, imp.impulse);
  }
  var.nlp.clip(x);
  return x;
}

}  // namespace hzd::gait
