"""tacan_core: kinematics of a ship-borne stabilised (TACAN) antenna platform.

After Jin, Guo, Chen, *Mathematical Model of TACAN Antenna Stable Platform of Naval
Vessels* (Shipbuilding of China, 2002). Radians, metres and seconds; NED geographic
frame. ``solve`` gives command angles, gimbal angles and the pointing error for ship
states; ``simulate`` runs them over a ship's motion; ``SCENARIOS`` holds the paper's
cases and realistic presets. See docs/conventions.md and docs/errata.md.
"""

from .geometry import Mast, ShipState
from .solver import MIN_RANGE_M, MODELS, Solution, SolutionFlags, solve

__version__ = "0.1.0"

__all__ = ["Mast", "ShipState", "solve", "Solution", "SolutionFlags", "MODELS", "MIN_RANGE_M",
           "__version__"]
