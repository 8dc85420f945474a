// gaitopt HZD core (internal): the symbolic (casadi::SX) functions of one domain of a
// variant: node constraints, virtual-constraint outputs at the start, phase, guard,
// impact, anchor and the held stance sole.
#pragma once

#include <string>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/gait/context.hpp"
#include "hzd/variant.hpp"

namespace hzd::gait {

/// One domain (single support) of a variant. nq, nv, nu: the robot's; n_out = out_idx.size()
/// (nu, or nu - 1 for a state phase, whose stance ankle pitch is not an output);
/// na = n_out (degree + 1) Bezier coefficients.
struct DomainSpec {
  int stance_side = 0;  ///< 0 right, 1 left
  std::string stance, swing, stance_sole, swing_sole;
  std::vector<int> out_idx;  ///< dim n_out, the output joints (indices into the nu joints)
  /// node (q nq, v nv, a nv, u nu, lam 6, alpha na, pth 2, tau 1, T 1) -> (dyn nv,
  /// contact_acc 6, output_dyn n_out, swing_z 1, separation 1);
  /// first (q, v, alpha, pth, tau, T) -> [y; dy] (2 n_out);
  /// phase (q) -> theta (1, the pelvis x);
  /// guard (q, v) -> ([z, R20, R21] of the swing sole, its world vz);
  /// impact (q, v-, v+, Lambda 6) -> (M dv - J^T Lambda (nv), J v+ (6), vz of the old stance);
  /// anchor (q) -> (x, y, R10) of the stance sole;
  /// stance_hold (q, v, q0) -> (pose error [p; rot] (6) against q0, LOCAL velocity J v (6)).
  casadi::Function node, first, phase, guard, impact, anchor, stance_hold;
};

/// The domain of variant `var` with stance `side` (0: right, 1: left), its functions built.
DomainSpec makeDomain(const Context& ctx, const Variant& var, int side);

}  // namespace hzd::gait
