// gaitopt HZD core: derivative kernels of a per-node constraint function, the Jacobian and
// the Hessian of w' node in its stacked input, as CasADi SX functions or as generated C
// compiled once and cached on disk (the NLP calls them at every node of every iteration).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <casadi/casadi.hpp>

namespace hzd {

/// Derivative kernels of a node function F(x_1, ..., x_m) -> (y_1, ..., y_r), all in the
/// stacked input z = [vec x_1; ...; vec x_m] (dim nz) and output y = [vec y_1; ...] (dim ny):
///   jac:  z -> (y, J = dy/dz)            J: ny x nz, sparse
///   hess: (z, w) -> triu(d2(w'y)/dz2)    w: dim ny; nz x nz, upper triangle, sparse
struct NodeKernels {
  casadi::Function jac, hess;
  bool compiled = false;  ///< loaded from a compiled shared library (else: CasADi's VM)
  int nz = 0, ny = 0;
};

/// The kernels of `node` (an SX function) in CasADi's VM.
NodeKernels vmKernels(const casadi::Function& node);

/// Directory of compiled kernels: $GAITOPT_KERNEL_CACHE, else $XDG_CACHE_HOME/gaitopt/kernels,
/// else ~/.cache/gaitopt/kernels. Kernels are compiled into it.
std::string kernelCacheDir();

/// Read-only directories of kernels compiled ahead of time (the package ships the bundled
/// robot's, compiled at build time, in `<package>/kernels`), searched after the cache:
/// those added with addKernelDir, then the entries of $GAITOPT_KERNEL_PATH (':'-separated).
/// $GAITOPT_KERNEL_PATH set to "none" searches none of them (the cache only).
std::vector<std::string> kernelSearchPath();

/// Add a read-only kernel directory to the search path (duplicates are ignored).
void addKernelDir(const std::string& dir);

/// The C compiler the kernels are built with ($CC, else cc), or "" if none is found.
std::string kernelCompiler();

/// Cache key of a node function's compiled kernels: a hash of its serialization, CasADi's
/// version and the compiler flags (16 hex digits). Not the compiler: kernels are plain C,
/// so those compiled by the build's compiler serve a runtime with another `cc`.
std::string kernelKey(const casadi::Function& node);

/// Compiled kernels of `node` from the cache or a directory of kernelSearchPath(), the
/// first that has them. Returns false (kernels untouched) on a miss.
bool cachedKernels(const casadi::Function& node, NodeKernels& kernels);

/// Generate, compile (cc; the Jacobian at -O1 and the Hessian at -Og, as two units built in
/// parallel) and cache the kernels of each of `nodes` that the cache lacks; a library is written under
/// a temporary name and renamed into place, so a killed compile leaves nothing half-written
/// and concurrent processes at worst compile the same kernel twice. Throws ModelError (one
/// line) when there is no compiler or a compile fails. `progress` (if set) is called with a
/// line per finished unit.
void compileKernels(const std::vector<casadi::Function>& nodes,
                    const std::function<void(const std::string&)>& progress = {});

}  // namespace hzd
