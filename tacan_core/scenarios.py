"""Named scenarios: the paper's two cases and realistic presets.

A :class:`Scenario` holds every input of :func:`simulate`; override any of them with
``dataclasses.replace(scenario, ...)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .geometry import Mast
from .motion import Harmonic, HarmonicMotion, ShipTrack, Target
from .simulation import MAX_SIMULATION_SAMPLES, SimulationResult, simulate

__all__ = ["Scenario", "SCENARIOS", "get_scenario", "UnknownScenarioError", "KNOT_MPS"]

#: One knot [m/s].
KNOT_MPS = 1852.0 / 3600.0


class UnknownScenarioError(KeyError):
    """No scenario of that name; ``str()`` lists the known ones."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "unknown scenario"


@dataclass(frozen=True)
class Scenario:
    """Every input of a simulation, by name. Units as in :func:`simulate`."""

    name: str
    description: str
    mast: Mast
    track: ShipTrack
    motion: HarmonicMotion
    target: Target
    duration: float
    rate: float
    lever_arm: bool = True
    translation: bool = True
    model: str = "exact"

    def run(self, max_samples: int = MAX_SIMULATION_SAMPLES) -> SimulationResult:
        """:func:`simulate` with this scenario's inputs."""
        return simulate(self.mast, self.track, self.motion, self.target, self.duration,
                        self.rate, lever_arm=self.lever_arm, translation=self.translation,
                        model=self.model, max_samples=max_samples)


_PAPER_MAST = Mast(offset=50.0, bearing=math.pi / 3, height=30.0)
_DEG = math.pi / 180.0

#: A frigate in sea state 5 (roll ±15° at 9 s, pitch ±4° at 6 s, yaw ±2° at 12 s,
#: heave ±1.5 m at 8 s) at 15 knots; TACAN on a mast 12 m aft of h and 25 m above it.
_FRIGATE_MOTION = HarmonicMotion(
    roll=Harmonic(15 * _DEG, 9.0), pitch=Harmonic(4 * _DEG, 6.0, 0.5),
    yaw=Harmonic(2 * _DEG, 12.0, 1.0), heave=Harmonic(1.5, 8.0, 0.3))
_FRIGATE_MAST = Mast(offset=12.0, bearing=math.pi, height=25.0)
_FRIGATE_TRACK = ShipTrack(position=(0.0, 0.0, 0.0), heading=0.0, speed=15 * KNOT_MPS)

_APPROACH_START = (10_000.0 * math.cos(30 * _DEG), 10_000.0 * math.sin(30 * _DEG), -600.0)
_APPROACH_SPEED = 70.0  # [m/s], an aircraft on approach

SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario(
        name="paper-case-1",
        description="Paper section 4, case 1: S=50 m, P=π/3, H=30 m, K=π/6, the paper's "
                    "motion (radians as printed), target (1000, 500, -150) m, ship at "
                    "(200, 100, -2) m; 20 s.",
        mast=_PAPER_MAST,
        track=ShipTrack(position=(200.0, 100.0, -2.0), heading=math.pi / 6),
        motion=HarmonicMotion.paper(), target=Target((1000.0, 500.0, -150.0)),
        duration=20.0, rate=100.0),
    Scenario(
        name="paper-case-2",
        description="Paper section 4, case 2: as case 1 with target (10000, 6000, -250) m "
                    "and ship at (800, 800, -3) m; 20 s.",
        mast=_PAPER_MAST,
        track=ShipTrack(position=(800.0, 800.0, -3.0), heading=math.pi / 6),
        motion=HarmonicMotion.paper(), target=Target((10000.0, 6000.0, -250.0)),
        duration=20.0, rate=100.0),
    Scenario(
        name="frigate-ss5",
        description="A frigate in sea state 5 (roll ±15° at 9 s, pitch ±4° at 6 s, yaw ±2° "
                    "at 12 s, heave ±1.5 m at 8 s) at 15 kn due north; an aircraft on "
                    "approach from 10 km at 600 m altitude, 70 m/s toward the ship's start; "
                    "120 s.",
        mast=_FRIGATE_MAST, track=_FRIGATE_TRACK, motion=_FRIGATE_MOTION,
        target=Target(_APPROACH_START, tuple(-_APPROACH_SPEED * c / 10_000.0
                                             for c in _APPROACH_START[:2]) + (3.5,)),
        duration=120.0, rate=50.0),
    Scenario(
        name="frigate-ss5-helo",
        description="The same frigate and sea; a helicopter 300 m astern and 60 m up, "
                    "keeping station at the ship's 15 kn: a near target, where the lever "
                    "arm matters most; 60 s.",
        mast=_FRIGATE_MAST, track=_FRIGATE_TRACK, motion=_FRIGATE_MOTION,
        target=Target((-300.0, 0.0, -60.0), (15 * KNOT_MPS, 0.0, 0.0)),
        duration=60.0, rate=50.0),
)}


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``; :class:`UnknownScenarioError` lists the known ones."""
    try:
        return SCENARIOS[name]
    except (KeyError, TypeError):
        raise UnknownScenarioError(
            f"scenario: unknown name {name!r}; known: {', '.join(SCENARIOS)}") from None
