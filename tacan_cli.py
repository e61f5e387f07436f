"""The ``tacan`` command: solve, reproduce, errata (tacan_core); serve and view (server, web).

This module is the only place that knows all three packages; each subcommand is a thin
call into one of them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

DEFAULT_HOST = "127.0.0.1"
DEFAULT_API_PORT = 8000
DEFAULT_VIEWER_PORT = 8080

def _solve(args: argparse.Namespace) -> int:
    from tacan_core import Mast, ShipState, solve

    rad = math.radians
    try:
        mast = Mast(offset=args.offset_m, bearing=rad(args.bearing_deg), height=args.height_m)
        ship = ShipState(position=tuple(args.position_m), heading=rad(args.heading_deg),
                         roll=rad(args.roll_deg), pitch=rad(args.pitch_deg), yaw=rad(args.yaw_deg))
        sol = solve(mast, ship, tuple(args.target_m), lever_arm=not args.no_lever_arm,
                    model=args.model)
    except ValueError as exc:
        print(f"tacan solve: {exc}", file=sys.stderr)
        return 2
    deg = math.degrees
    out = {
        "command": {"azimuth_deg": deg(sol.azimuth), "elevation_deg": deg(sol.elevation)},
        "gimbal": {"alpha_deg": deg(sol.alpha), "gamma_deg": deg(sol.gamma),
                   "beta_deg": deg(sol.beta)},
        "platform_centre_m": [float(v) for v in sol.platform_centre],
        "true_platform_centre_m": [float(v) for v in sol.true_platform_centre],
        "range_m": float(sol.range),
        "pointing_error_deg": deg(sol.pointing_error),
        "flags": {k: bool(v) for k, v in sol.flags.as_dict().items()},
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    rows = [("model", f"{args.model}, lever arm {'off' if args.no_lever_arm else 'on'}"),
            ("azimuth Ψk", f"{out['command']['azimuth_deg']:12.6f} deg"),
            ("elevation βk", f"{out['command']['elevation_deg']:12.6f} deg"),
            ("gimbal α (azimuth)", f"{out['gimbal']['alpha_deg']:12.6f} deg"),
            ("gimbal γ (cross-level)", f"{out['gimbal']['gamma_deg']:12.6f} deg"),
            ("gimbal β (elevation)", f"{out['gimbal']['beta_deg']:12.6f} deg"),
            ("platform centre f", "  ".join(f"{v:.3f}" for v in out["platform_centre_m"]) + " m"),
            ("true platform centre", "  ".join(f"{v:.3f}" for v in out["true_platform_centre_m"])
             + " m"),
            ("range", f"{out['range_m']:.3f} m"),
            ("pointing error", f"{out['pointing_error_deg']:.3e} deg"),
            ("flags", ", ".join(k for k, v in out["flags"].items() if v) or "none")]
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")
    return 0

def _reproduce(args: argparse.Namespace) -> int:
    from tacan_core.reproduce import format_markdown, reproduction, write_plots

    reports = reproduction()
    print("Max |x| and RMS over 20 s at 100 Hz, degrees.\n")
    print(format_markdown(reports))
    if args.plots:
        for path in write_plots(reports, args.plots):
            print(f"wrote {path}")
    return 0

def _errata(args: argparse.Namespace) -> int:
    from tacan_core.errata import run_demo

    try:
        print(run_demo(args.id))
    except ValueError as exc:
        print(f"tacan errata: {exc}", file=sys.stderr)
        return 2
    return 0

def _env_port(name: str, default: int) -> int:
    raw = os.environ.get(name)
    if raw is None:
        return default
    try:
        return int(raw)
    except ValueError:
        raise SystemExit(f"tacan: {name} must be an integer port, got {raw!r}") from None

def _serve(args: argparse.Namespace) -> int:
    from server.main import serve

    serve(host=args.host, port=args.port, viewer_port=None if args.no_viewer else args.viewer_port)
    return 0

def _view(args: argparse.Namespace) -> int:
    from web.viewer import run_viewer

    run_viewer(host=args.host, port=args.viewer_port, scenario=args.scenario)
    return 0

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tacan", description="Stabilised TACAN antenna platform: kinematics, API, viewer.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("solve", help="command and gimbal angles for one ship state",
                       description="Degrees and metres; NED geographic frame. Defaults: the "
                                   "paper's case 1 at t = 0 with a 10° roll.")
    p.add_argument("--offset-m", type=float, default=50.0, help="S, mast offset [m]")
    p.add_argument("--bearing-deg", type=float, default=60.0,
                   help="P, bearing of the mast from the bow, toward port [deg]")
    p.add_argument("--height-m", type=float, default=30.0, help="H, mast height [m]")
    p.add_argument("--position-m", type=float, nargs=3, default=[200.0, 100.0, -2.0],
                   metavar=("X", "Y", "Z"), help="h, the ship's centre [m, NED]")
    p.add_argument("--heading-deg", type=float, default=30.0, help="K [deg]")
    p.add_argument("--roll-deg", type=float, default=10.0, help="φ [deg]")
    p.add_argument("--pitch-deg", type=float, default=3.0, help="θ [deg]")
    p.add_argument("--yaw-deg", type=float, default=2.0, help="ψ [deg]")
    p.add_argument("--target-m", type=float, nargs=3, default=[1000.0, 500.0, -150.0],
                   metavar=("X", "Y", "Z"), help="A, the target [m, NED]")
    p.add_argument("--model", choices=("exact", "paper"), default="exact")
    p.add_argument("--no-lever-arm", action="store_true", help="ignore the lever arm")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_solve)

    p = sub.add_parser("reproduce", help="the paper's simulations, printed and exact")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures (needs matplotlib)")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser("errata", help="numeric demonstrations of the printed text's errors")
    p.add_argument("id", nargs="?", help="one erratum, e.g. E10 (default: all)")
    p.set_defaults(func=_errata)

    host = os.environ.get("TACAN_HOST", DEFAULT_HOST)
    p = sub.add_parser("serve", help="the REST API and the 3-D viewer")
    p.add_argument("--host", default=host, help=f"bind address (TACAN_HOST, default {DEFAULT_HOST})")
    p.add_argument("--port", type=int, default=_env_port("TACAN_PORT", DEFAULT_API_PORT),
                   help=f"API port (TACAN_PORT, default {DEFAULT_API_PORT})")
    p.add_argument("--viewer-port", type=int,
                   default=_env_port("TACAN_VIEWER_PORT", DEFAULT_VIEWER_PORT),
                   help=f"viewer port (TACAN_VIEWER_PORT, default {DEFAULT_VIEWER_PORT})")
    p.add_argument("--no-viewer", action="store_true", help="the API alone")
    p.set_defaults(func=_serve)

    p = sub.add_parser("view", help="the 3-D viewer alone")
    p.add_argument("--host", default=host)
    p.add_argument("--viewer-port", type=int,
                   default=_env_port("TACAN_VIEWER_PORT", DEFAULT_VIEWER_PORT))
    p.add_argument("--scenario", default="paper-case-1")
    p.set_defaults(func=_view)
    return parser

def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)

if __name__ == "__main__":
    raise SystemExit(main())
