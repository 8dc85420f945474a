// gaitopt HZD core (internal): how Ipopt gets a variant's derivatives. The split plan
// (constant structure of the derivatives assembled from per-node kernels,
// hzd/split_derivatives.hpp) where it applies, else those of the NLP expanded to one SX
// graph (CasADi's VM). Made once per variant, then fixed and shared by its Ipopt instances.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/gait/transcription.hpp"
#include "hzd/gait_options.hpp"
#include "hzd/split_derivatives.hpp"

namespace hzd::gait {

/// The constant structure of a variant's split derivatives: g(x) = g_rest(x) + A Y with
/// Y the stacked node outputs (dim nY), Z = B x + z0 the stacked node inputs (dim nZ).
struct SplitPlan {
  struct Block {
    int node, K, z_off, y_off, ny;  ///< node: index into `nodes`
  };
  std::vector<casadi::Function> nodes;  ///< distinct node functions
  std::vector<Block> blocks;            ///< one per NodeCall, in order
  casadi::DM A, B;                      ///< ng x nY, nZ x nx
  casadi::Function zfun;                ///< (x, p) -> Z
  casadi::Function rest_jac;            ///< (x, p) -> (g_rest, jac g_rest)
  casadi::Function rest_hess;           ///< (x, p, lam_f, lam_g) -> triu hess of the rest
};

/// The derivative side of a variant, built at its first Ipopt instance (derivatives()
/// of GaitProblem and compileKernels build parts of it earlier).
struct VariantDerivatives {
  /// VariantModel::problem expanded to one SX graph {"x", "p", "f", "g"} (Ipopt's f, g and
  /// gradient come from it); empty until expand().
  casadi::SXDict expanded;
  /// Null where kernels do not apply (once plan_done).
  std::unique_ptr<SplitPlan> plan;
  bool plan_done = false;
  /// The derivatives assembled from the node kernels (null: the expanded graph's).
  /// Declared before grad_f, jac_g and hess_l, which refer to its callbacks.
  std::unique_ptr<SplitDerivatives> split;
  /// "vm", "vm-split" or "compiled"; empty until chooseBackend().
  std::string backend;
  /// Gradient, constraint Jacobian, Hessian of the Lagrangian: the split ones, or those the
  /// first Ipopt instance generated from `expanded`; shared by the variant's other instances.
  casadi::Function grad_f, jac_g, hess_l;
};

/// The distinct node functions of a variant (in order of first use).
std::vector<casadi::Function> nodeFunctions(const VariantModel& m);

/// The split plan of `m` (cached in `d`), or null where it does not apply: f uses a node
/// output, g is not linear in them with constant coefficients, or a node input is not
/// affine in x (Hermite-Simpson mid-points). Symbolic work only, no kernels.
const SplitPlan* splitPlan(const VariantModel& m, VariantDerivatives& d);

/// Expand the NLP into d.expanded (once).
void expand(const VariantModel& m, VariantDerivatives& d);

/// Decide how the derivatives are evaluated (GaitOptions::derivatives) and build the split
/// derivatives where kernels are used (checked against the NLP's constraints). Sets
/// d.backend (and d.jac_g, d.hess_l for split derivatives); needs d.expanded.
void chooseBackend(const GaitOptions& opt, const VariantModel& m, VariantDerivatives& d);

}  // namespace hzd::gait
