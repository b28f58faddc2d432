"""``coaster-exudyn animate RUN_DIR --out ride.mp4``: a saved run as a video, headless."""
from __future__ import annotations

from ..errors import InputError


def add_parser(sub):
    p = sub.add_parser("animate", help="render a saved real-system run to MP4 or GIF (no window)",
                       description="Draw the train of a run saved with simulate(out_dir=...) in "
                                   "its simulated poses (boxes for front axle, cars and bogies, "
                                   "discs for wheels coloured by normal force) frame by frame "
                                   "with matplotlib off-screen, the camera following one body, "
                                   "and encode the frames as MP4 (ffmpeg of imageio-ffmpeg) or "
                                   "GIF (Pillow).")
    p.add_argument("run_dir", help="directory with metadata.json, arrays.npz and solution.txt")
    p.add_argument("--out", default=None,
                   help="output file, .mp4 or .gif (default RUN_DIR/ride.mp4)")
    p.add_argument("--frames", type=int, default=None,
                   help="number of frames spread over the run (default: real time at --fps)")
    p.add_argument("--follow", default="car1",
                   help="body the camera follows: front_axle, car1, car2, ... (default car1)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    p.add_argument("--size", default="960x540", help="frame size WIDTHxHEIGHT in pixels (default 960x540)")
    p.set_defaults(func=_run)


def _size(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise InputError(f"must be WIDTHxHEIGHT in pixels, e.g. 960x540, got {text!r}",
                         where="--size") from None
    return w, h


def _run(args) -> int:
    from pathlib import Path

    from ..plotting.animation import render_animation
    out = Path(args.out) if args.out else Path(args.run_dir) / "ride.mp4"
    try:
        st = render_animation(args.run_dir, out, frames=args.frames, follow=args.follow,
                              fps=args.fps, size=_size(args.size), progress=True, stats=True)
    except InputError as exc:
        # name the command-line option rather than the keyword argument
        if exc.where in ("frames", "follow", "fps", "size", "out"):
            raise InputError(exc.detail, source=exc.source, where=f"--{exc.where}") from None
        raise
    kib = st.path.stat().st_size / 1024
    print(f"wrote {st.path} ({st.n_frames} frames {st.size[0]}x{st.size[1]}, {kib:.0f} KiB); "
          f"{st.render_s_per_frame:.3f} s per frame to render, {st.total_s:.1f} s in all")
    return 0
