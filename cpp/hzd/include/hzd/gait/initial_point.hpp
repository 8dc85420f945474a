// gaitopt HZD core (internal): the initial NLP point of a cold start, from guessed
// trajectories or from a standing pose.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hzd/gait/context.hpp"
#include "hzd/gait/transcription.hpp"
#include "hzd/gait_problem.hpp"

namespace hzd::gait {

/// Resample rows of `m` (K x n, at times t, ascending, dim K) at the N points
/// t0 + (t1 - t0) f_k (f: dim N, in [0, 1]); N x n.
Eigen::MatrixXd resample(const Eigen::VectorXd& t, const Eigen::MatrixXd& m,
                         const std::vector<double>& f);

/// A scaled NLP point (dim nx) of `m` for command `c`: per domain, `guess[d]` resampled
/// to the mesh (if given, >= 2 times), else the standing pose `standing` (dim nu; other
/// sizes: zero) gliding at the commanded velocity; torques and wrench that balance the
/// motion, Bezier coefficients fitted to it, the impact map at its last node. Clipped into
/// the variable bounds.
std::vector<double> initialPoint(const Context& ctx, const VariantModel& m, const GaitCommand& c,
                                 const std::vector<DomainGuess>& guess,
                                 const Eigen::VectorXd& standing);

}  // namespace hzd::gait
