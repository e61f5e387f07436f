"""The controls a geodetic scenario cannot use, disabled while one is loaded.

The heading, ship-speed and rate-of-turn sliders edit a flat ``ShipTrack``; the target's
N, E, D vectors a flat ``Target``; "Ship translation" off (the paper's uncompensated
command) is defined for a flat track only (``tacan_core.reference_state``). For a
geodetic scenario (``Scenario.geodetic``) these are disabled (the sliders show the
track's course and speed; the vectors are hidden and a note describes the preset's
track and target), and re-enabled for a flat one (unless the viewer is read-only).

Their validators stay in place: :meth:`GeoControls.guard` wraps each one, so a value a
tab sends for one of them is refused while a geodetic scenario is loaded (a disabled
widget stops a page, not a hand-written websocket message), and checked by its own
validator otherwise.

What it cannot do: edit a geodetic track or target from the GUI (choose a preset).
"""

from __future__ import annotations

from typing import Any, Callable

from . import access
from .geo import describe


class GeoControls:
    """Enables and disables the flat-only controls of a :class:`web.controls.Controls`.

    Build it inside the GUI's "Target" folder (its note goes there), after the
    controls it names exist.
    """

    def __init__(self, gui, controls) -> None:
        self.controls = controls
        self.note = gui.add_markdown("", visible=False)
        c = controls
        #: sliders and the checkbox: disabled for a geodetic scenario
        self.disabled_when_geodetic = (c.K, c.ship_speed, c.turn_rate, c.translation)
        #: the target's vectors: hidden (and disabled) for a geodetic target
        self.hidden_when_geodetic = (c.target_pos, c.target_vel)
        self._geodetic = None

    @property
    def flat_only(self) -> tuple:
        return self.disabled_when_geodetic + self.hidden_when_geodetic

    def apply(self, config) -> None:
        """Show the controls as ``config`` allows (call on every scenario change)."""
        geodetic = bool(config.geodetic)
        if geodetic:
            self.note.content = describe(config)
        if geodetic == self._geodetic:
            return
        self._geodetic = geodetic
        off = geodetic or self.controls.readonly
        for h in self.flat_only:
            h.disabled = off
        for h in self.hidden_when_geodetic:
            h.visible = not geodetic
        self.note.visible = geodetic

    def guard(self, validators: list) -> list:
        """``validators`` (``(handle, check, shared)`` triples) with the flat-only
        controls' checks wrapped by :func:`flat_only`."""
        mine = {id(h) for h in self.flat_only}
        return [(h, flat_only(self.controls.state, check, h.label) if id(h) in mine else check, shared)
                for h, check, shared in validators]


def flat_only(state, check: Callable[[Any], Any], label: str) -> Callable[[Any], Any]:
    """A validator that refuses every value while ``state``'s scenario is geodetic, and
    applies ``check`` otherwise."""
    def validate(value):
        if state.config.geodetic:
            raise access.Rejected(f"{label!r} edits a flat scenario only; "
                                  f"{state.config.name!r} is geodetic")
        return check(value)
    return validate
