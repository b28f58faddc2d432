"""Benchmark: evaluate 1e5 stations (position + frame) on the demo track."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(out_dir="out/bench", quick=False) -> dict:
    n, rounds = (1000, 1) if quick else (100_000, 5)
    from coaster_exudyn.tracks import Track
    track = Track.from_file(ROOT / "tracks" / "demo.toml")
    s = np.random.default_rng(0).uniform(0.0, track.length, n)
    track.position_and_frame(s[:10])
    best = np.inf
    for _ in range(rounds):
        t0 = time.perf_counter()
        track.position_and_frame(s)
        best = min(best, time.perf_counter() - t0)
    result = {"stations": len(s), "seconds_position_frame": best,
              "stations_per_second": len(s) / best}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_tracks.json").write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _benchlib
    a = _benchlib.parse_bench_args(__doc__)
    print(main(a.out, quick=a.quick))
