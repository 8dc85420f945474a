// gaitopt HZD core (internal): the Ipopt instances of a variant, one per kind of start
// (their options differ), and the mutable solver state of a variant (the "data" of
// Crocoddyl's model/data split; VariantModel is the model).
#pragma once

#include <array>
#include <memory>

#include <casadi/casadi.hpp>

#include "hzd/gait/derivative_plan.hpp"
#include "hzd/gait/transcription.hpp"
#include "hzd/gait_options.hpp"
#include "hzd/stall_guard.hpp"
#include "hzd/variant.hpp"

namespace hzd::gait {

/// Solver state of one variant.
struct VariantData {
  /// Stall guards of the guarded instances, by StartKind (declared first: they outlive
  /// the instances that call them).
  std::array<std::unique_ptr<StallGuard>, kStartKinds> stall_guards;
  /// Ipopt instances by StartKind, built at first use (outside the timed solve).
  std::array<casadi::Function, kStartKinds> solvers;
  /// Solves run by each instance (attempts; a retry counts in its own kind).
  std::array<int, kStartKinds> solves{};
};

/// Function-name prefix of the Ipopt instance of a start kind ("gait", "gait_warm", ...).
const char* instancePrefix(StartKind k);

/// Ipopt options of a kind of start (plus the GAITOPT_IPOPT overrides). A lifted start is
/// an exact KKT point: it is kept where it is (no push into the interior).
casadi::Dict ipoptOptions(const GaitOptions& opt, StartKind kind);

/// Initial mu of a warm start at a new command of this kind.
double warmMu(const GaitOptions& opt, StartKind kind);
/// Whether the stall guard watches the instance of this kind.
bool guarded(const GaitOptions& opt, StartKind kind);

/// The Ipopt instance of a start kind, built at first use (the first one of a variant
/// expands the NLP and makes the derivative functions, shared with the others).
casadi::Function& instance(const GaitOptions& opt, const VariantModel& m,
                           VariantDerivatives& d, VariantData& data, StartKind kind);

/// Set the thread count of the OpenBLAS that the casadi wheel's MUMPS links (loaded with
/// the Ipopt plugin). Returns false if no such library is loaded in the process.
bool setBlasThreads(int n);

}  // namespace hzd::gait
