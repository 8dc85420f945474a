// gaitopt HZD core (internal): the transcription of a variant into its NLP, the immutable
// part of a variant (the "model" of Crocoddyl's model/data split; VariantData in
// hzd/gait/ipopt_instances.hpp is the mutable part).
#pragma once

#include <memory>
#include <vector>

#include <casadi/casadi.hpp>

#include "hzd/gait/context.hpp"
#include "hzd/gait/domain_functions.hpp"
#include "hzd/nlp_builder.hpp"
#include "hzd/variant.hpp"

namespace hzd::gait {

/// One mapped call of a node function in the NLP: its K columns of stacked inputs (Z: nz x K,
/// the node function's inputs stacked row-wise) and its outputs (as returned by the call).
struct NodeCall {
  casadi::Function node;
  casadi::MX Z;
  std::vector<casadi::MX> outs;
  int K = 0;
};

/// The NLP of one variant: x (dim nx, scaled), p = (vx, vy), f, g (dim ng). Variable blocks
/// per domain s = 0, 1: T<s> (1), q<s>, v<s>, a<s> (nq or nv x N), u<s> (nu x N), lam<s>
/// (6 x N), alpha<s> (n_out (degree + 1)), phase<s> (2, state phase only), vplus<s> (nv),
/// impulse<s> (6); Hermite-Simpson adds a_mid<s>, u_mid<s>, lam_mid<s> (N - 1 columns).
struct VariantModel {
  Variant key;
  std::vector<DomainSpec> domains;  ///< key.domains of them
  NlpBuilder nlp;                   ///< named blocks, bounds, scaling
  casadi::MXDict problem;           ///< {"x", "p", "f", "g"}
  /// The node-function calls of `problem` (for the derivative plan).
  std::vector<NodeCall> node_calls;
  casadi::Function g_fun;     ///< (x, p) -> g
  casadi::Function cost_fun;  ///< (x, p) -> the torque cost (as GaitResult::objective)
};

/// Build the NLP of variant `key` (symbolic work only; no Ipopt instance).
std::unique_ptr<VariantModel> transcribe(const Context& ctx, const Variant& key);

}  // namespace hzd::gait
