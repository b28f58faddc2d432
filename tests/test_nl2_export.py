"""NoLimits 2 export, NL2 wrapper tracks, stall warnings, and an analytic
twisted curve read from an NL2 CSV (issues 15 and 16)."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from coaster_exudyn import cli
from coaster_exudyn.errors import InputError
from coaster_exudyn.tracks import Track
from coaster_exudyn.tracks.nl2 import COLUMNS, NL2_TO_WORLD

ELEMENTS = [
    {"type": "straight", "length": 20.0},
    {"type": "curve", "name": "turn", "radius": 25.0, "angle_deg": 120.0, "bank": "auto",
     "design_speed": 15.0, "transition": 20.0},
    {"type": "straight", "length": 10.0},
    {"type": "heartline_roll", "name": "roll", "roll_rate_deg": 8.0, "transition": 12.0},
    {"type": "crest", "radius": 40.0, "angle_deg": 20.0, "transition": 10.0},
    {"type": "straight", "length": 10.0},
]


@pytest.fixture(scope="module")
def element_track():
    return Track.from_elements(ELEMENTS, start={"position": [0.0, 0.0, 20.0]}, name="twisted")


def test_csv_format(element_track, tmp_path):
    p = element_track.to_nl2_csv(tmp_path / "t.csv", step=0.5)
    lines = p.read_text().splitlines()
    assert lines[0] == "\t".join(f'"{c}"' for c in COLUMNS)
    rows = list(csv.reader(lines[1:], delimiter="\t"))
    vals = np.array([[float(x) for x in r] for r in rows])
    assert vals[0, 0] == 1 and vals[-1, 0] == len(rows)
    # open track: nodes from s = 0 to the end, ~0.5 m apart
    assert len(rows) == len(element_track.stations(0.5))
    F, Lf, U = vals[:, 4:7], vals[:, 7:10], vals[:, 10:13]
    # NL2's own frame: Up = Front x Left (9 decimals: 1e-8)
    np.testing.assert_allclose(np.cross(F, Lf), U, atol=1e-8)
    # Y up: the start (world z = 20 m) is at NL2 Y = 20 m, heading world +x = NL2 +Z
    np.testing.assert_allclose(vals[0, 1:4], [0.0, 20.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(F[0], [0.0, 0.0, 1.0], atol=1e-9)


def test_round_trip(element_track, tmp_path):
    """element track -> CSV -> Track.from_nl2_csv reproduces the track."""
    tr = element_track
    back = Track.from_nl2_csv(tr.to_nl2_csv(tmp_path / "t.csv", step=0.5))
    # arc length: the quintic spline through 0.5 m nodes gives the length
    # back to ~1e-6 m (measured 2e-8 m of 206 m)
    assert back.length == pytest.approx(tr.length, abs=1e-5)
    s = np.linspace(0.0, tr.length, 4001)
    r0, R0 = tr.position_and_frame(s)
    r1, R1 = back.position_and_frame(s)
    # position: quintic spline through nodes 0.5 m apart on curvature up to
    # 0.05 1/m (error ~ h^6 kappa'''''): measured 2e-7 m; 1e-5 m is far below a
    # wrong axis mapping or a shifted station (>= 0.5 m)
    assert np.abs(r1 - r0).max() < 1e-5
    # frame: the Up cubic spline through 0.5 m nodes with a roll rate up to
    # 0.14 rad/m: measured 2e-6; 1e-4 rad is 0.006 deg
    assert np.abs(R1 - R0).max() < 1e-4
    dphi = np.angle(np.exp(1j * (back.bank_angle(s) - tr.bank_angle(s))))
    assert np.abs(dphi).max() < 1e-4
    # the rate, differentiated from the splines: 1e-3 rad/m of 0.14
    assert np.abs(back.angular_rate(s[10:-10]) - tr.angular_rate(s[10:-10])).max() < 1e-3


def test_cli_exports_and_warns_on_stall(element_track, tmp_path, capsys):
    """`coaster-exudyn track --export-nl2`; an NL2 layout without drives stalls
    on its first rise and the command says where and why."""
    csv_path = tmp_path / "layout.csv"
    rc = cli.main(["track", str(_rising_layout(tmp_path)), "--out", str(tmp_path / "fig"),
                   "--export-nl2", str(csv_path)])
    assert rc == 1            # a stall anywhere is a failure (exit 1), the export is written
    err = capsys.readouterr().err
    assert "no drive section" in err and "rising slope" in err
    # the stall station is where the energy of a 1 m/s start runs out: the
    # track has risen v0^2 / (2 g0) = 0.051 m there (within the ride's 0.25 m
    # station step; the message rounds to 0.1 m)
    s_stop = float(err.split("stops at s = ")[1].split(" m")[0])
    tr = Track.from_file(tmp_path / "rise.toml")
    s = np.linspace(0.0, tr.length, 20001)
    s_expected = s[np.argmax(tr.elevation(s) >= 1.0 / (2 * 9.80665))]
    assert abs(s_stop - s_expected) < 0.35
    assert Track.from_nl2_csv(csv_path).length == pytest.approx(
        Track.from_file(tmp_path / "rise.toml").length, abs=1e-4)


def _rising_layout(tmp_path):
    p = tmp_path / "rise.toml"
    p.write_text('[[elements]]\ntype = "straight"\nlength = 20.0\n'
                 '[[elements]]\ntype = "valley"\nradius = 20.0\nangle_deg = 20.0\n'
                 '[[elements]]\ntype = "straight"\nlength = 30.0\n')
    return p


def test_ideal_cli_warns_on_stall(tmp_path, capsys):
    rc = cli.main(["ideal", str(_rising_layout(tmp_path)), "--out", str(tmp_path / "ideal"),
                   "--s-start", "15", "--v-start", "2"])
    assert rc == 1    # stalled
    err = capsys.readouterr().err
    assert "warning: no drive section" in err and "rising slope" in err


# ------------------------------------------------------------- NL2 wrapper
OVAL = [{"type": "straight", "length": 15.0},
        {"type": "curve", "name": "c1", "radius": 15.0, "angle_deg": 180.0, "bank_deg": 20.0,
         "transition": 10.0},
        {"type": "straight", "length": 30.0},
        {"type": "curve", "name": "c2", "radius": 15.0, "angle_deg": 180.0, "bank_deg": 20.0,
         "transition": 10.0},
        {"type": "straight", "length": 15.0}]


def _open_export(tmp_path, drop=10):
    """A closed oval exported, its last ``drop`` nodes (on its last straight) cut."""
    oval = Track.from_elements(OVAL, closed=True)
    p = oval.to_nl2_csv(tmp_path / "oval_full.csv", step=0.5)
    lines = p.read_text().splitlines()
    cut = tmp_path / "oval.csv"
    cut.write_text("\n".join(lines[:-drop]) + "\n")
    return oval, cut


def test_wrapper_closes_names_regions_and_drives(tmp_path):
    oval, _ = _open_export(tmp_path)
    (tmp_path / "tracks").mkdir()
    (tmp_path / "oval.csv").rename(tmp_path / "tracks" / "oval.csv")
    toml = tmp_path / "tracks" / "layout.toml"
    c1 = oval.element_extents["c1"]
    toml.write_text(f'''nl2 = "oval.csv"
close = "straight"
[[region]]
name = "first_curve"
s_start = {c1[0]}
s_end = {c1[1]}
[[drive]]
kind = "station"
name = "station"
s_start = 1.0
s_end = 10.0
speed = 1.0
force = 5000.0
[[drive]]
kind = "lift"
element = "first_curve"
speed = 3.0
force = 50000.0
''')
    tr = Track.from_file(toml)
    assert tr.closed
    # the straight closes the 5 m gap: the circuit's length comes back
    # within the spline's error at the two joins (measured ~1e-4 m)
    assert tr.length == pytest.approx(oval.length, abs=5e-3)
    assert tr.element_extents == {"first_curve": c1}
    lift = next(d for d in tr.drives if d.kind == "lift")
    assert (lift.s_start, lift.s_end) == c1
    # the geometry is the oval's
    s = np.linspace(0.0, oval.length - 6.0, 500)
    assert np.abs(tr.position(s) - oval.position(s)).max() < 1e-3


@pytest.mark.parametrize("extra,where", [
    ('close = "curve"\n', "close"),
    ('[[region]]\nname = "x"\ns_start = 10.0\ns_end = 5000.0\n', "region[0].s_end"),
    ('[[region]]\nname = "x"\ns_start = 10.0\ns_end = 20.0\ncolour = 1\n', "region[0].colour"),
    ('[[drive]]\nkind = "lift"\nelement = "nowhere"\nspeed = 3.0\nforce = 1.0\n',
     "drive[0].element"),
    ('elements = []\n', "elements"),
])
def test_wrapper_bad_input(tmp_path, extra, where):
    _open_export(tmp_path)
    toml = tmp_path / "layout.toml"
    toml.write_text('nl2 = "oval.csv"\n' + extra)
    with pytest.raises(InputError) as exc:
        Track.from_file(toml)
    assert exc.value.where == where
    assert exc.value.source == str(toml)


def test_wrapper_missing_csv(tmp_path):
    toml = tmp_path / "layout.toml"
    toml.write_text('nl2 = "missing.csv"\n')
    with pytest.raises(InputError, match="no such file") as exc:
        Track.from_file(toml)
    assert exc.value.where == "nl2"


def test_close_straight_refuses_a_gap_off_the_tangent(tmp_path):
    """Cutting nodes off a curve leaves a gap a straight cannot close."""
    oval = Track.from_elements(OVAL, closed=True)
    lines = oval.to_nl2_csv(tmp_path / "full.csv", step=0.5).read_text().splitlines()
    n_straight = int(15.0 / oval.length * (len(lines) - 1))
    cut = tmp_path / "oval.csv"
    cut.write_text("\n".join(lines[:-(n_straight + 20)]) + "\n")   # into curve c2
    toml = tmp_path / "layout.toml"
    toml.write_text('nl2 = "oval.csv"\nclose = "straight"\n')
    with pytest.raises(InputError, match="deg off") as exc:
        Track.from_file(toml)
    assert exc.value.where == "close"


# --------------------------------------------- analytic twisted curve in NL2
H, RHO, LT, U_ROLL = 1.2, math.radians(8.0), 12.0, 57.0   # [m], [rad/m], [m], [m]


def _phi(u):
    """Roll about the heartline axis: rate RHO with C2 smootherstep ramps over LT."""
    def G(y):
        return LT * (2.5 * y**4 - 3 * y**5 + y**6)

    def g(y):
        return 10 * y**3 - 15 * y**4 + 6 * y**5

    uc = np.clip(u, 0.0, U_ROLL)
    phi = RHO * (LT / 2 + (uc - LT))
    dphi = np.full_like(uc, RHO)
    a = uc < LT
    phi[a], dphi[a] = RHO * G(uc[a] / LT), RHO * g(uc[a] / LT)
    e = uc > U_ROLL - LT
    y = (U_ROLL - uc[e]) / LT
    phi[e], dphi[e] = RHO * (U_ROLL - LT - G(y)), RHO * g(y)
    dphi[(u < 0) | (u > U_ROLL)] = 0.0
    return phi, dphi


def write_analytic_roll_csv(path, spacing=0.4):
    """A heartline roll written from its closed form: centerline
    c(u) = (u, H sin phi, H (1 - cos phi)), up n = (0, -sin phi, cos phi),
    tangent (1, H phi' cos phi, H phi' sin phi)/q (world axes), 40 m of
    straight before and after, converted to NL2 axes."""
    u = np.linspace(-40.0, U_ROLL + 40.0, int(round((U_ROLL + 80.0) / spacing)) + 1)
    phi, dphi = _phi(u)
    c = np.stack([u, H * np.sin(phi), H * (1 - np.cos(phi))], 1)
    t = np.stack([np.ones_like(u), H * dphi * np.cos(phi), H * dphi * np.sin(phi)], 1)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n = np.stack([0 * u, -np.sin(phi), np.cos(phi)], 1)
    b = np.cross(n, t)
    to_nl2 = NL2_TO_WORLD.T
    lines = [",".join(f'"{k}"' for k in COLUMNS)]
    for i in range(len(u)):
        vals = np.concatenate([x[i] @ to_nl2.T for x in (c, t, b, n)])
        lines.append(",".join([str(i + 1)] + [f"{v:.6f}" for v in vals]))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_analytic_roll_csv_matches_the_element(tmp_path):
    """The element builder's heartline roll equals the closed form read from NL2."""
    nl2 = Track.from_nl2_csv(write_analytic_roll_csv(tmp_path / "roll.csv"))
    el = Track.from_elements([{"type": "straight", "length": 40.0},
                              {"type": "heartline_roll", "length": U_ROLL, "transition": LT,
                               "heartline": H},
                              {"type": "straight", "length": 40.0}],
                             start={"position": [-40.0, 0.0, 0.0]})
    # the CSV holds 6 decimals (1e-6 m, 1e-6 rad) and nodes 0.4 m apart
    assert nl2.length == pytest.approx(el.length, abs=1e-4)
    s = np.linspace(0.0, el.length, 3001)
    assert np.abs(nl2.position(s) - el.position(s)).max() < 1e-4
    assert np.abs(nl2.frame(s) - el.frame(s)).max() < 1e-4


def test_analytic_roll_csv_rides(tmp_path, train):
    """The NL2 heartline roll ridden by the default train at 17 m/s with
    creep, as the element-built roll of tests/test_twisted_tracks.py."""
    from coaster_exudyn.analysis.filters import butterworth_lowpass
    from coaster_exudyn.contact import kernel as contact_kernel
    from coaster_exudyn.real.simulate import simulate
    from coaster_exudyn.real.builder import RealOptions

    from conftest import constant_speed_ride, rail_kw

    track = Track.from_nl2_csv(write_analytic_roll_csv(tmp_path / "roll.csv"), **rail_kw(train))
    s0 = 40.0 - 6.0
    r = simulate(track, train, ride=constant_speed_ride(s0, 17.0, t_end=10.0), duration=2.0,
                 options=RealOptions(tangential=True), progress=False)
    assert not r.partial
    # the same bounds as tests/test_twisted_tracks.py, for the same reasons
    assert (-r.wheel_diag[:, :, contact_kernel.D_DELTA]).max() < 5e-3
    e = r.kinetic + r.potential + r.elastic - r.drive_work + r.dissipated
    assert np.abs(e - e[0]).max() < 1e-4 * r.kinetic.mean()
    fs = 1.0 / (r.t[1] - r.t[0])
    late = r.t > 0.3
    err = np.abs(butterworth_lowpass(r.car_acc, 5.0, fs, axis=0)
                 - butterworth_lowpass(r.car_acc_ideal, 5.0, fs, axis=0))[late]
    assert err.max() < 0.05
