#include "hzd/node_kernels.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include <signal.h>
#include <unistd.h>

#include <casadi/config.h>

#include "hzd/robot_model.hpp"  // ModelError

namespace hzd {

using casadi::Function;
using casadi::SX;

namespace fs = std::filesystem;

namespace {

/// Compiler flags of the two units. Measured (benchmarks/codegen.py --node, humanoid23):
/// the Jacobian at -O1 runs 4.1x the VM (-Og: 3.8x) and compiles in ~10 s; the Hessian runs
/// 2.6-3.0x the VM at -O1 and -Og alike, and compiles in 27 s at -O1, 20 s at -Og (register
/// allocation of one huge function dominates). -O0 is barely faster than the VM (1.1-1.3x),
/// -O2 compiles ~3x longer.
constexpr const char* kJacFlags = "-O1 -shared -fPIC";
constexpr const char* kHessFlags = "-Og -shared -fPIC";
constexpr const char* kSalt = "gaitopt-node-kernels-v2";

std::string hex64(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool onPath(const std::string& exe) {
  if (exe.find('/') != std::string::npos) return access(exe.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && access((dir + "/" + exe).c_str(), X_OK) == 0) return true;
  return false;
}

std::string libraryPath(const std::string& dir, const std::string& key, const char* which) {
  return dir + "/node_" + key + "_" + which + ".so";
}

std::mutex& dirsMutex() {
  static std::mutex m;
  return m;
}

std::vector<std::string>& addedDirs() {
  static std::vector<std::string> dirs;
  return dirs;
}

}  // namespace

NodeKernels vmKernels(const Function& node) {
  std::vector<SX> xs;
  int nz = 0;
  for (casadi_int i = 0; i < node.n_in(); ++i) nz += static_cast<int>(node.nnz_in(i));
  const SX z = SX::sym("z", nz);
  int off = 0;
  for (casadi_int i = 0; i < node.n_in(); ++i) {
    const casadi::Sparsity& sp = node.sparsity_in(i);
    if (!sp.is_dense()) throw std::logic_error("vmKernels: node inputs must be dense");
    xs.push_back(SX::reshape(z(casadi::Slice(off, off + static_cast<int>(sp.nnz()))), sp.size1(), sp.size2()));
    off += static_cast<int>(sp.nnz());
  }
  std::vector<SX> ys = node(xs);
  for (auto& y : ys) y = SX::vec(SX::densify(y));
  const SX y = SX::vertcat(ys);
  const SX w = SX::sym("w", y.size1());
  NodeKernels k;
  k.nz = nz;
  k.ny = static_cast<int>(y.size1());
  k.jac = Function("kjac", {z}, {y, SX::jacobian(y, z)}, {"z"}, {"y", "jac"});
  k.hess = Function("khess", {z, w}, {SX::triu(SX::hessian(SX::dot(w, y), z))}, {"z", "w"}, {"hess"});
  return k;
}

std::string kernelCacheDir() {
  if (const char* d = std::getenv("GAITOPT_KERNEL_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/gaitopt/kernels";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/gaitopt/kernels";
  return (fs::temp_directory_path() / "gaitopt-kernels").string();
}

std::vector<std::string> kernelSearchPath() {
  const char* env = std::getenv("GAITOPT_KERNEL_PATH");
  if (env && std::string(env) == "none") return {};
  std::vector<std::string> out;
  {
    std::lock_guard<std::mutex> lock(dirsMutex());
    out = addedDirs();
  }
  if (env) {
    std::stringstream ss(env);
    std::string dir;
    while (std::getline(ss, dir, ':'))
      if (!dir.empty() && std::find(out.begin(), out.end(), dir) == out.end()) out.push_back(dir);
  }
  return out;
}

void addKernelDir(const std::string& dir) {
  std::lock_guard<std::mutex> lock(dirsMutex());
  auto& dirs = addedDirs();
  if (!dir.empty() && std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(dir);
}

std::string kernelCompiler() {
  if (const char* cc = std::getenv("CC"); cc && *cc) return onPath(cc) ? cc : "";
  for (const char* c : {"cc", "gcc", "clang"})
    if (onPath(c)) return c;
  return "";
}

std::string kernelKey(const Function& node) {
  std::uint64_t h = fnv1a(kSalt);
  h = fnv1a(node.serialize(), h);
  h = fnv1a(CASADI_VERSION_STRING, h);
  h = fnv1a(std::string(kJacFlags) + " / " + kHessFlags, h);
  return hex64(h);
}

namespace {

/// The kernels of `node` (key `key`) in `dir`; false if absent, unreadable or not this
/// function's.
bool kernelsIn(const std::string& dir, const std::string& key, const Function& node, NodeKernels& kernels) {
  const std::string lj = libraryPath(dir, key, "jac"), lh = libraryPath(dir, key, "hess");
  std::error_code ec;
  if (!fs::exists(lj, ec) || !fs::exists(lh, ec)) return false;
  NodeKernels k;
  try {
    k.jac = casadi::external("kjac", lj);
    k.hess = casadi::external("khess", lh);
  } catch (const std::exception&) {
    return false;  // unreadable or foreign library: treated as a miss (recompiled)
  }
  k.nz = static_cast<int>(k.jac.nnz_in(0));
  k.ny = static_cast<int>(k.jac.nnz_out(0));
  casadi_int nz = 0, ny = 0;
  for (casadi_int i = 0; i < node.n_in(); ++i) nz += node.nnz_in(i);
  for (casadi_int i = 0; i < node.n_out(); ++i) ny += node.numel_out(i);
  if (k.jac.n_in() != 1 || k.jac.n_out() != 2 || k.hess.n_in() != 2 || k.nz != nz || k.ny != ny ||
      k.hess.nnz_in(0) != nz || k.hess.nnz_in(1) != ny)
    return false;  // not this node function's kernels (a hash collision): a miss
  k.compiled = true;
  kernels = std::move(k);
  return true;
}

}  // namespace

bool cachedKernels(const Function& node, NodeKernels& kernels) {
  const std::string key = kernelKey(node);
  if (kernelsIn(kernelCacheDir(), key, node, kernels)) return true;
  for (const auto& dir : kernelSearchPath())
    if (kernelsIn(dir, key, node, kernels)) return true;
  return false;
}

void compileKernels(const std::vector<Function>& nodes,
                    const std::function<void(const std::string&)>& progress) {
  struct Unit {
    Function f;
    std::string key, which, path;
  };
  std::vector<Unit> units;
  for (const auto& node : nodes) {
    NodeKernels probe;
    if (cachedKernels(node, probe)) continue;
    const std::string key = kernelKey(node);
    bool seen = false;
    for (const auto& u : units) seen = seen || u.key == key;
    if (seen) continue;
    const NodeKernels k = vmKernels(node);
    const std::string dir = kernelCacheDir();
    units.push_back({k.jac, key, "jac", libraryPath(dir, key, "jac")});
    units.push_back({k.hess, key, "hess", libraryPath(dir, key, "hess")});
  }
  if (units.empty()) return;
  const std::string cc = kernelCompiler();
  if (cc.empty())
    throw ModelError("cannot compile derivative kernels: no C compiler (set CC, or use derivatives 'vm')");
  const std::string dir = kernelCacheDir();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ModelError("cannot create the kernel cache " + dir + ": " + ec.message());
  // Leftovers of compiles that were killed (tmp_<pid>_... of processes no longer running).
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("tmp_", 0) != 0) continue;
    const long pid = std::strtol(n.c_str() + 4, nullptr, 10);
    if (pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
  if (progress)
    progress("compiling " + std::to_string(units.size() / 2) + " node function(s) into " + dir +
             " (once; ~30 s of CPU each, the units in parallel)");

  // Generate the C files one after the other (CasADi), then compile them in parallel.
  std::vector<std::string> tmps;
  for (std::size_t i = 0; i < units.size(); ++i) {
    const std::string stem = "node_" + units[i].key + "_" + units[i].which;
    const std::string name = "tmp_" + std::to_string(getpid()) + "_" + stem;
    try {
      casadi::CodeGenerator cg(name + ".c", casadi::Dict{{"with_header", false}});
      cg.add(units[i].f);
      cg.generate(dir + "/");
    } catch (const std::exception& e) {
      throw ModelError("cannot generate " + stem + ".c in " + dir + ": " + e.what());
    }
    tmps.push_back(dir + "/" + name);
  }
  std::mutex m;
  std::string error;
  auto build = [&](std::size_t i) {
    const Unit& u = units[i];
    const std::string& tmp = tmps[i];
    const std::string c_file = tmp + ".c", so_tmp = tmp + ".so";
    const std::string cmd = quote(cc) + " " + (u.which == "hess" ? kHessFlags : kJacFlags) + " -o " + quote(so_tmp) + " " + quote(c_file) +
                            " -lm > " + quote(tmp + ".log") + " 2>&1";
    const int rc = std::system(cmd.c_str());
    std::error_code e2;
    fs::remove(c_file, e2);
    std::lock_guard<std::mutex> lock(m);
    if (rc != 0) {
      error = "compiling the " + u.which + " kernel " + u.key + " failed (" + cc + "; log: " + tmp + ".log)";
      fs::remove(so_tmp, e2);
      return;
    }
    fs::remove(tmp + ".log", e2);
    fs::rename(so_tmp, u.path, e2);
    if (e2) error = "cannot write " + u.path + ": " + e2.message();
    else if (progress) progress("compiled the " + u.which + " kernel " + u.key);
  };
  // A pool of workers pulling units (the Hessians, the longer ones, first).
  const unsigned workers = std::max(1u, std::min<unsigned>(std::thread::hardware_concurrency(), 4u));
  std::vector<std::size_t> order;
  for (const char* which : {"hess", "jac"})
    for (std::size_t i = 0; i < units.size(); ++i)
      if (units[i].which == which) order.push_back(i);
  std::size_t next = 0;
  auto worker = [&]() {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= order.size() || !error.empty()) return;
        i = order[next++];
      }
      build(i);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) {
    for (const auto& t : tmps) fs::remove(t + ".c", ec);
    throw ModelError(error);
  }
}

}  // namespace hzd
