"""tcpcal: robot tool centre point (TCP) calibration with a stereo camera (docs/python.md)."""
from ._tcpcal import *  # noqa: F401,F403
from ._tcpcal import __version__, __doc__  # noqa: F401
