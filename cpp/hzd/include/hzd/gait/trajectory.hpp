// gaitopt HZD core (internal): trajectories of a domain in and out of an NLP point, and
// the mirror image of a domain (the second step of a one-step gait).
#pragma once

#include <vector>

#include "hzd/gait/context.hpp"
#include "hzd/gait/transcription.hpp"
#include "hzd/gait_problem.hpp"

namespace hzd::gait {

/// Domain `di` of the scaled NLP point x (dim nx) of `m`, as node trajectories.
DomainTrajectory extract(const Context& ctx, const VariantModel& m, int di,
                         const std::vector<double>& x);

/// The mirror image of `d` (the other stance), shifted by dx along x (positions, and the
/// state phase range).
DomainTrajectory mirrored(const Context& ctx, const DomainTrajectory& d, double dx);

/// Write the trajectories of `d` into the variable blocks of domain `di` of `m` in x (dim
/// nx). Throws ModelError if an output joint of `m` is not one of `d`.
void setDomain(const Context& ctx, const VariantModel& m, int di, const DomainTrajectory& d,
               std::vector<double>& x);

}  // namespace hzd::gait
