"""Shared pytest setup: make the in-repo Python packages under python/ importable, and give
each pytest run its own (empty) kernel cache, so that no test depends on compiled derivative
kernels a developer has in ~/.cache/gaitopt/kernels (docs/hzd.md)."""

import atexit
import os
import shutil
import sys
import tempfile

os.environ["GAITOPT_KERNEL_CACHE"] = tempfile.mkdtemp(prefix="gaitopt-kernels-test-")
atexit.register(shutil.rmtree, os.environ["GAITOPT_KERNEL_CACHE"], ignore_errors=True)

_PYTHON_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python")
if _PYTHON_DIR not in sys.path:
    sys.path.insert(0, _PYTHON_DIR)
