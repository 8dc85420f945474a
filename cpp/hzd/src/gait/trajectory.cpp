#include "hzd/gait/trajectory.hpp"

#include <algorithm>

namespace hzd::gait {

DomainTrajectory extract(const Context& ctx, const VariantModel& var, int di,
                         const std::vector<double>& x) {
  const int N = ctx.opt.nodes, M = ctx.opt.degree;
  const DomainSpec& d = var.domains[di];
  const NlpBuilder& nlp = var.nlp;
  const std::string s = std::to_string(di);
  DomainTrajectory out;
  out.stance = d.stance;
  const double T = nlp.get(x, "T" + s)(0, 0);
  const std::vector<double> frac = ctx.opt.meshFractions();
  out.t.resize(N);
  for (int k = 0; k < N; ++k) out.t[k] = T * frac[k];
  out.q = nlp.get(x, "q" + s).transpose();
  out.v = nlp.get(x, "v" + s).transpose();
  out.a = nlp.get(x, "a" + s).transpose();
  out.u = nlp.get(x, "u" + s).transpose();
  out.wrench = nlp.get(x, "lam" + s).transpose();
  if (nlp.hasVariable("a_mid" + s)) {
    out.t_mid.resize(N - 1);
    for (int k = 0; k < N - 1; ++k) out.t_mid[k] = 0.5 * (out.t[k] + out.t[k + 1]);
    out.a_mid = nlp.get(x, "a_mid" + s).transpose();
    out.u_mid = nlp.get(x, "u_mid" + s).transpose();
    out.wrench_mid = nlp.get(x, "lam_mid" + s).transpose();
    out.q_mid.resize(N - 1, ctx.robot.nq());
    out.v_mid.resize(N - 1, ctx.robot.nv());
    for (int k = 0; k < N - 1; ++k) {
      const double h = out.t[k + 1] - out.t[k];
      out.q_mid.row(k) = (out.q.row(k) + out.q.row(k + 1)) / 2 + h / 8 * (out.v.row(k) - out.v.row(k + 1));
      out.v_mid.row(k) = (out.v.row(k) + out.v.row(k + 1)) / 2 + h / 8 * (out.a.row(k) - out.a.row(k + 1));
    }
  }
  const Eigen::MatrixXd alpha = nlp.get(x, "alpha" + s);
  const int n_out = static_cast<int>(d.out_idx.size());
  out.bezier.resize(n_out, M + 1);
  for (int i = 0; i < n_out; ++i)
    for (int j = 0; j <= M; ++j) out.bezier(i, j) = alpha(i * (M + 1) + j, 0);
  out.output_joints = d.out_idx;
  if (!var.key.statePhase()) {
    out.phase_type = "time";
    out.phase_min = 0.0;
    out.phase_max = T;
  } else {
    out.phase_type = "state";
    const Eigen::MatrixXd pth = nlp.get(x, "phase" + s);
    out.phase_min = pth(0, 0);
    out.phase_max = pth(1, 0);
  }
  out.v_minus = out.v.row(N - 1).transpose();
  out.v_plus = nlp.get(x, "vplus" + s);
  out.impulse = nlp.get(x, "impulse" + s);
  return out;
}

DomainTrajectory mirrored(const Context& ctx, const DomainTrajectory& d, double dx) {
  const MirrorMap& mirror = ctx.mirror;
  DomainTrajectory m = d;
  m.stance = d.stance == "right" ? "left" : "right";
  auto mapStates = [&](const Eigen::MatrixXd& X, bool shift) {
    Eigen::MatrixXd Y(X.rows(), X.cols());
    for (int k = 0; k < X.rows(); ++k) {
      Y.row(k) = mirror.state(X.row(k).transpose()).transpose();
      if (shift) Y(k, 0) += dx;
    }
    return Y;
  };
  auto mapJoints = [&](const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y(X.rows(), X.cols());
    for (int k = 0; k < X.rows(); ++k) Y.row(k) = mirror.joints(X.row(k).transpose()).transpose();
    return Y;
  };
  auto mapWrench = [&](const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y(X.rows(), 6);
    for (int k = 0; k < X.rows(); ++k)
      Y.row(k) = MirrorMap::wrench(X.row(k).transpose()).transpose();
    return Y;
  };
  m.q = mapStates(d.q, true);
  m.v = mapStates(d.v, false);
  m.a = mapStates(d.a, false);
  m.u = mapJoints(d.u);
  m.wrench = mapWrench(d.wrench);
  if (d.q_mid.size()) {
    m.q_mid = mapStates(d.q_mid, true);
    m.v_mid = mapStates(d.v_mid, false);
    m.a_mid = mapStates(d.a_mid, false);
    m.u_mid = mapJoints(d.u_mid);
    m.wrench_mid = mapWrench(d.wrench_mid);
  }
  for (std::size_t i = 0; i < d.output_joints.size(); ++i) {
    const int j = mirror.perm[d.output_joints[i]];
    m.output_joints[i] = j;
    m.bezier.row(i) = mirror.sign[j] * d.bezier.row(i);
  }
  if (d.phase_type == "state") {  // theta = pelvis x, shifted with the step
    m.phase_min = d.phase_min + dx;
    m.phase_max = d.phase_max + dx;
  }
  m.v_minus = mirror.state(d.v_minus);
  m.v_plus = mirror.state(d.v_plus);
  m.impulse = MirrorMap::wrench(d.impulse);
  return m;
}

void setDomain(const Context& ctx, const VariantModel& var, int di, const DomainTrajectory& d,
               std::vector<double>& x) {
  const int M = ctx.opt.degree;
  const NlpBuilder& nlp = var.nlp;
  const std::string s = std::to_string(di);
  nlp.set(x, "T" + s, Eigen::MatrixXd::Constant(1, 1, d.t[d.t.size() - 1] - d.t[0]));
  nlp.set(x, "q" + s, d.q.transpose());
  nlp.set(x, "v" + s, d.v.transpose());
  nlp.set(x, "a" + s, d.a.transpose());
  nlp.set(x, "u" + s, d.u.transpose());
  nlp.set(x, "lam" + s, d.wrench.transpose());
  if (nlp.hasVariable("a_mid" + s)) {
    nlp.set(x, "a_mid" + s, d.a_mid.transpose());
    nlp.set(x, "u_mid" + s, d.u_mid.transpose());
    nlp.set(x, "lam_mid" + s, d.wrench_mid.transpose());
  }
  const std::vector<int>& out = var.domains[di].out_idx;
  Eigen::MatrixXd alpha(out.size() * (M + 1), 1);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto it = std::find(d.output_joints.begin(), d.output_joints.end(), out[i]);
    if (it == d.output_joints.end())
      throw ModelError("setDomain: output joint " + std::to_string(out[i]) + " not in the trajectory");
    const int r = static_cast<int>(it - d.output_joints.begin());
    for (int j = 0; j <= M; ++j) alpha(i * (M + 1) + j, 0) = d.bezier(r, j);
  }
  nlp.set(x, "alpha" + s, alpha);
  if (nlp.hasVariable("phase" + s))
    nlp.set(x, "phase" + s, Eigen::Vector2d(d.phase_min, d.phase_max));
  nlp.set(x, "vplus" + s, d.v_plus);
  nlp.set(x, "impulse" + s, d.impulse);
}

}  // namespace hzd::gait
