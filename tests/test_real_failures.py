"""Failures say where and why (issue 15): the time, s_z, the track element
and the wheel, and the partial result is saved."""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.errors import SimulationError
from coaster_exudyn.excitation.impulse import Impulse
from coaster_exudyn.real.results import RideResult
from coaster_exudyn.real.recorder import failure_diagnosis
from coaster_exudyn.tracks import Track
from coaster_exudyn.contact import kernel as contact_kernel

from conftest import constant_speed_ride, rail_kw


def test_a_derailment_names_element_and_wheel_and_keeps_the_result(train, tmp_path):
    # a 30 MN pulse over 2 ms (60 kN s) throws car 1 off its rails within
    # 70 ms: far beyond anything physical, so the run must stop, not go on
    track = Track.from_elements([{"type": "straight", "name": "runway", "length": 30.0},
                                 {"type": "curve", "name": "bend", "radius": 20.0,
                                  "angle_deg": 90.0, "bank_deg": 25.0},
                                 {"type": "straight", "length": 30.0}], **rail_kw(train))
    s0 = track.element_extents["bend"][0] + 8.0
    kick = Impulse(body="car1", s_position=s0 + 1.0, duration=0.002,
                   force=(0.0, 3e7, 3e7), name="kick")
    with pytest.raises(SimulationError) as exc:
        simulate_kw = dict(ride=constant_speed_ride(s0, 15.0), duration=0.3, progress=False,
                           impulses=[kick], out_dir=tmp_path / "run")
        from coaster_exudyn.real.simulate import simulate
        simulate(track, train, **simulate_kw)
    msg = str(exc.value)
    assert "element 'bend'" in msg and "car 1" in msg and "left its rail" in msg
    saved = RideResult.load(tmp_path / "run")
    assert saved.partial and len(saved.t) > 10


def test_failure_diagnosis_names_the_wheel_whose_contact_jumped():
    # the solver's last (failing) contact evaluation against the last
    # accepted output: the wheel with the largest change of penetration
    from types import SimpleNamespace
    last = np.zeros((3, contact_kernel.D_NCOLS))
    now = last.copy()
    now[1, contact_kernel.D_DELTA] = 1e-4
    now[2, contact_kernel.D_DELTA], now[2, contact_kernel.D_FN] = 4e-3, 5000.0
    rec = SimpleNamespace(rows={"diag": [last]},
                          labels=[(0, "left", "running", "front"), (1, "left", "side", "rear"),
                                  (2, "right", "upstop", "front")])
    text = failure_diagnosis(rec, now)
    assert "car 2, right bogie, front upstop wheel" in text and "4.000 mm" in text
    now[0, contact_kernel.D_DELTA] = np.nan
    assert "non-finite" in failure_diagnosis(rec, now) and "front axle" in failure_diagnosis(rec, now)
