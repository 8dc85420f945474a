"""``python -m gaitopt.modelgen``: the entry point named in the generated URDF/MJCF headers.

The generator is :mod:`gaitopt.robot.modelgen`; this module only runs it (the header text is
part of the files' bytes, hence of the robot's model hash, so it keeps this name).
"""

import sys

from gaitopt.robot.modelgen import main

if __name__ == "__main__":
    sys.exit(main())
