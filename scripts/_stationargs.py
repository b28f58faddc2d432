"""The options the station-scanning scripts share (``frozen_check.py``,
``stability_map.py``): the model files, the station range, the contact
cases and the output directory."""
from __future__ import annotations

import argparse
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def station_parser(description, *, s_from, s_to, cases, out) -> argparse.ArgumentParser:
    """An ArgumentParser with ``--track``, ``--train`` (the demo track and the
    default train), ``--s-from``, ``--s-to`` [m], ``--cases`` and ``--out``,
    with these defaults; a script adds its own options."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--track", type=Path, default=ROOT / "tracks" / "demo.toml")
    p.add_argument("--train", type=Path, default=ROOT / "models" / "default.toml")
    p.add_argument("--s-from", type=float, default=s_from, help="first station [m]")
    p.add_argument("--s-to", type=float, default=s_to, help="last station [m]")
    p.add_argument("--cases", default=cases,
                   help="comma list of normal,tangential (creep forces off / on)")
    p.add_argument("--out", type=Path, default=Path(out), help="output directory")
    return p
