// gaitopt HZD core (internal): the lift of a converged one-step (mirrored) gait to a
// primal-dual point of the two-domain variant of the same phase (GaitProblem::
// twoDomainStart documents what it is).
#pragma once

#include "hzd/gait/context.hpp"
#include "hzd/gait/transcription.hpp"
#include "hzd/gait_problem.hpp"

namespace hzd::gait {

/// The lift of `r1` (a result of `one`, x / lam_x dim one.nlp.nx(), lam_g dim one.nlp.ng())
/// to `two` (two.key == one.key.withDomains(2)) at (r1.command.vx, 0): x, lam_g, lam_x of
/// `two`'s sizes, its domains, violation and objective; lifted = true. Throws
/// std::logic_error where a block has no mirror correspondence.
GaitResult liftToTwoDomains(const Context& ctx, const VariantModel& one, const VariantModel& two,
                            const GaitResult& r1);

}  // namespace hzd::gait
