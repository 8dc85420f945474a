// Bindings: where the compiled derivative kernels are looked up (hzd/node_kernels.hpp).
#include <dlfcn.h>

#include <filesystem>
#include <string>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "hzd/node_kernels.hpp"

namespace py = pybind11;

namespace gaitopt_bindings {

namespace {

/// `<directory of this module>/kernels`: where the package ships the kernels compiled at
/// build time (CMakeLists.txt, gaitopt.kernels).
std::string packageKernelDir() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&packageKernelDir), &info) == 0 || !info.dli_fname) return "";
  return (std::filesystem::path(info.dli_fname).parent_path() / "kernels").string();
}

}  // namespace

void bindKernels(py::module_& m) {
  const std::string shipped = packageKernelDir();
  if (!shipped.empty()) hzd::addKernelDir(shipped);
  m.def("package_kernel_dir", [shipped]() { return shipped; },
        "<directory of this module>/kernels: the kernels compiled when the package was built "
        "(on the kernel search path).");
  m.def("kernel_cache_dir", &hzd::kernelCacheDir,
        "Directory that derivative kernels are compiled into: $GAITOPT_KERNEL_CACHE, else "
        "$XDG_CACHE_HOME/gaitopt/kernels, else ~/.cache/gaitopt/kernels.");
  m.def("kernel_search_path", &hzd::kernelSearchPath,
        "Read-only kernel directories searched after the cache: the package's own "
        "(package_kernel_dir(), compiled at build time), those of add_kernel_dir, then "
        "$GAITOPT_KERNEL_PATH (':'-separated; 'none': no directory but the cache).");
  m.def("add_kernel_dir", &hzd::addKernelDir, py::arg("dir"),
        "Add a read-only directory of compiled kernels to the search path.");
}

}  // namespace gaitopt_bindings
