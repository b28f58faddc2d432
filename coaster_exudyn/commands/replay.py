"""``coaster-exudyn replay RESULT_DIR``: a saved run in Exudyn's viewer, following the train."""
from __future__ import annotations


def add_parser(sub):
    p = sub.add_parser("replay", help="replay a saved real-system run in Exudyn's viewer",
                       description="Rebuild the model of a run saved with simulate(out_dir=...) "
                                   "and open Exudyn's solution viewer on its solution.txt, the "
                                   "camera following one body of the train and the wheels "
                                   "coloured by their normal force (dark blue 0 to dark red at "
                                   "the run's largest load).")
    p.add_argument("result_dir", help="directory with metadata.json, arrays.npz and solution.txt")
    p.add_argument("--follow", default="car1",
                   help="body the camera follows: front_axle, car1, car2, ... (default car1)")
    p.add_argument("--camera", choices=("chase", "world"), default="chase",
                   help="chase: the view turns with the followed body; world: it keeps the "
                        "world's directions and only moves (default chase)")
    # default None: VIEWER_ZOOM, read in _run; importing real.replay here would load
    # Exudyn and the numba kernels (0.8 s) for every command of the CLI
    p.add_argument("--zoom", type=float, default=None,
                   help="Exudyn's initial zoom, smaller is closer (default 4, "
                        "coaster_exudyn.real.replay.VIEWER_ZOOM)")
    p.add_argument("--no-wheel-forces", action="store_true",
                   help="do not draw the wheels coloured by normal force")
    p.add_argument("--check", action="store_true",
                   help="only rebuild, check the solution file against the model and set up the "
                        "view (no window)")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..real.replay import VIEWER_ZOOM, configure_viewer, load_saved_run, replay
    kw = dict(follow=args.follow, zoom=VIEWER_ZOOM if args.zoom is None else args.zoom,
              camera=args.camera, wheel_forces=not args.no_wheel_forces)
    if args.check:
        run = load_saved_run(args.result_dir, graphics=True)
        view = configure_viewer(run, **kw)
        print(f"{args.result_dir}: {len(run.solution['data'])} frames of {run.n_ode2} coordinates "
              "match the rebuilt model")
        scale = view["force_scale"]
        print(f"view: follows {view['follow']} ({view['camera']} camera, marker {view['marker']}), "
              f"zoom {view['zoom']:g}"
              + (f", wheels coloured 0 to {scale / 1e3:g} kN" if scale else ""))
        return 0
    if not has_display():
        from ..errors import InputError
        # Exudyn's renderer aborts the process without one (exit 134, no message)
        raise InputError("no display to open Exudyn's viewer on (DISPLAY and WAYLAND_DISPLAY "
                         "are not set): use --check to verify the run without a window, or "
                         "`coaster-exudyn animate` to write the ride as a GIF or MP4",
                         source=args.result_dir)
    replay(args.result_dir, **kw)
    return 0


def has_display(environ=None) -> bool:
    """Whether a window can open: on Linux and other X11/Wayland systems a
    DISPLAY or WAYLAND_DISPLAY; macOS and Windows always have one."""
    import os
    import sys
    env = os.environ if environ is None else environ
    if sys.platform == "darwin" or sys.platform.startswith("win"):
        return True
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))
