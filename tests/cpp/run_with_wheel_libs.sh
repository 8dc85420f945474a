#!/bin/sh
# ctest launcher: run a C++ test with the pin and casadi wheel libraries of a Python on
# the library path: $GAITOPT_PYTHON (set by CMake to the build's interpreter), else python3.
py="${GAITOPT_PYTHON:-python3}"
libs=$("$py" -c "import importlib.util as u, os
c = os.path.dirname(os.path.dirname(u.find_spec('cmeel').origin))
k = os.path.dirname(u.find_spec('casadi').origin)
print(os.path.join(c, 'cmeel.prefix', 'lib') + ':' + k)") || {
  echo "run_with_wheel_libs: $py cannot find the pin and casadi wheels" >&2; exit 1; }
LD_LIBRARY_PATH="$libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" exec "$@"
