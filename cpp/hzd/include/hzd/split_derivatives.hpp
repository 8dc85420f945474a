// gaitopt HZD core: the constraint Jacobian and Lagrangian Hessian of the gait NLP assembled
// from per-node derivative kernels (compiled, hzd/node_kernels.hpp) and the derivatives of
// the rest of the NLP (CasADi's VM), for Ipopt through nlpsol's "jac_g" / "hess_lag".
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/node_kernels.hpp"

namespace hzd {

/// One mapped call of a node function in the NLP: K columns; column k's stacked input is
/// Z[z_off + k nz, + nz) of the NLP's node-input vector Z, its stacked output
/// Y[y_off + k ny, + ny) of the node-output vector Y (nz, ny: the kernels').
struct NodeBlock {
  NodeKernels kernels;
  int K = 0, z_off = 0, y_off = 0;
};

/// Derivatives of an NLP (x: dim nx, p: dim np) of the form
///   f(x),  g(x) = g_rest(x) + A Y,  Y = [node_b(z_bk)]_{b,k},  Z = zfun(x) = B x + z0,
/// with A (ng x nY) and B (nZ x nx) constant:
///   jac_g  = jac g_rest + A blockdiag(J_bk) B,
///   hess_l = triu hess(lam_f f + lam_g' g_rest) + sum_bk B_bk' H_bk(z_bk, (A' lam_g)_bk) B_bk,
/// where J, H are the kernels' outputs. The assembly runs through precomputed scatter lists
/// (one multiply-add per kernel nonzero and contribution).
class SplitDerivatives {
 public:
  /// zfun: (x, p) -> Z (dim nZ); rest_jac: (x, p) -> (g_rest, jac); rest_hess: (x, p, lam_f,
  /// lam_g) -> triu hess, as made by Function::factory of the rest's (f, g_rest).
  /// jac_mask (if not null or empty, ng x nx): the Jacobian's structural pattern (of the whole NLP's
  /// graph); assembled entries outside it are structurally zero (e.g. the Bezier terms that
  /// vanish at a constant tau = 0) and dropped, so that Ipopt sees the same pattern (and MUMPS
  /// the same ordering) as with the expanded graph.
  SplitDerivatives(const std::string& name, const casadi::Function& zfun, const casadi::DM& A,
                   const casadi::DM& B, std::vector<NodeBlock> blocks,
                   const casadi::Function& rest_jac, const casadi::Function& rest_hess,
                   const casadi::Sparsity& jac_mask = casadi::Sparsity());
  ~SplitDerivatives();

  /// (x, p) -> (g, jac_g_x): the signature of nlpsol's "jac_g" option.
  casadi::Function jacobian() const;
  /// (x, p, lam_f, lam_g) -> triu_hess_gamma_x_x: the signature of nlpsol's "hess_lag".
  casadi::Function hessian() const;
  /// Whether all kernels are compiled ones.
  bool compiled() const;

  struct Data;

 private:
  std::shared_ptr<Data> data_;
  class Jac;
  class Hess;
  std::unique_ptr<Jac> jac_;
  std::unique_ptr<Hess> hess_;
};

}  // namespace hzd
