"""Build step: compile the bundled robot's derivative kernels with the module just built.

    python cmake/compile_kernels.py CORE_MODULE PYTHON_SRC OUT_DIR [ROBOT_DIR]

Loads CORE_MODULE (the built ``_core`` extension) as ``gaitopt._core`` next to the package
sources in PYTHON_SRC, then runs :func:`gaitopt.kernels.main` (``--out OUT_DIR``). Run by
CMakeLists.txt (option GAITOPT_PRECOMPILE_KERNELS); the package installs OUT_DIR as
``gaitopt/kernels``.
"""

import importlib.machinery
import importlib.util
import sys


def main() -> int:
    if len(sys.argv) not in (4, 5):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    core_path, src, out = sys.argv[1:4]
    sys.path.insert(0, src)
    import gaitopt  # the sources; its __init__ imports nothing

    loader = importlib.machinery.ExtensionFileLoader("gaitopt._core", core_path)
    spec = importlib.util.spec_from_file_location("gaitopt._core", core_path, loader=loader)
    core = importlib.util.module_from_spec(spec)
    sys.modules["gaitopt._core"] = core
    loader.exec_module(core)
    gaitopt._core = core
    from gaitopt import kernels

    return kernels.main(["--out", out] + (["--robot", sys.argv[4]] if len(sys.argv) == 5 else []))


if __name__ == "__main__":
    sys.exit(main())
