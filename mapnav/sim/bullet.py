"""The one place mapnav imports PyBullet: quietly.

PyBullet prints "pybullet build time: ..." to stderr from C when it is first imported; a user who
gets one clear error line on bad input must not also get that banner.
"""

from __future__ import annotations

import os
import sys


def pybullet():
    """The pybullet module, imported with the C-level stderr silenced the first time."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            import pybullet as p
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return p
