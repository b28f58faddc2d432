"""Bad track input raises InputError naming the file, row or key."""
from pathlib import Path

import numpy as np
import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.tracks import DriveSection, Track
from coaster_exudyn.tracks.nl2 import COLUMNS

from conftest import ROOT

# a public-domain NoLimits 2 telemetry recording (tests/data/SOURCES.md)
RECORDING = Path(__file__).resolve().parent / "data" / "nl2_telemetry_ride_recording.csv"
HEADER = ",".join(f'"{c}"' for c in COLUMNS)


def _row(i, pos, front=(0, 0, 1), left=(1, 0, 0), up=(0, 1, 0)):
    return ",".join([str(i)] + [f"{v:.6f}" for v in (*pos, *front, *left, *up)])


def _straight_rows(n=6, spacing=0.5):
    return [_row(i + 1, (0.0, 2.0, i * spacing)) for i in range(n)]


def _write(tmp_path, rows, header=HEADER, name="t.csv"):
    p = tmp_path / name
    p.write_text("\n".join([header] + rows))
    return p


def test_good_straight_csv_reads(tmp_path):
    tr = Track.from_nl2_csv(_write(tmp_path, _straight_rows()))
    assert tr.length == pytest.approx(2.5, abs=1e-9)
    # NL2 Z forward -> world x, NL2 Y up -> world z
    np.testing.assert_allclose(tr.position(1.0), [1.0, 0.0, 2.0], atol=1e-9)


def test_telemetry_recording_is_not_a_spline():
    with pytest.raises(InputError, match="missing columns") as exc:
        Track.from_nl2_csv(RECORDING)
    assert exc.value.source == str(RECORDING)
    assert "PosX" in str(exc.value)


def test_missing_column(tmp_path):
    header = HEADER.replace(',"UpZ"', "")
    rows = [r.rsplit(",", 1)[0] for r in _straight_rows()]
    with pytest.raises(InputError, match="UpZ") as exc:
        Track.from_nl2_csv(_write(tmp_path, rows, header))
    assert exc.value.where == "row 1 (header)"


@pytest.mark.parametrize("bad", ["nan", "inf", "abc"])
def test_non_finite_value(tmp_path, bad):
    rows = _straight_rows()
    rows[2] = rows[2].replace("1.000000", bad, 1)
    with pytest.raises(InputError) as exc:
        Track.from_nl2_csv(_write(tmp_path, rows))
    assert exc.value.where == "row 4"       # header is row 1, data row 3 is file row 4


def test_too_few_points(tmp_path):
    with pytest.raises(InputError, match="at least 4"):
        Track.from_nl2_csv(_write(tmp_path, _straight_rows(3)))


def test_repeated_point(tmp_path):
    rows = _straight_rows()
    rows.insert(3, _row(4, (0.0, 2.0, 1.0)))
    with pytest.raises(InputError, match="repeats") as exc:
        Track.from_nl2_csv(_write(tmp_path, rows))
    assert exc.value.where == "row 5"


def test_frame_not_orthonormal(tmp_path):
    rows = _straight_rows()
    rows[1] = _row(2, (0.0, 2.0, 0.5), up=(0.0, 1.0, 0.1))   # Up not unit, not orthogonal
    with pytest.raises(InputError, match="Up") as exc:
        Track.from_nl2_csv(_write(tmp_path, rows))
    assert exc.value.where == "row 3"


def test_left_handed_frame(tmp_path):
    rows = [_row(i + 1, (0.0, 2.0, i * 0.5), left=(-1, 0, 0)) for i in range(6)]
    with pytest.raises(InputError, match="Front x Left"):
        Track.from_nl2_csv(_write(tmp_path, rows))


def test_kink(tmp_path):
    pos = [(0.0, 2.0, 0.0), (0.0, 2.0, 0.5), (0.0, 2.0, 1.0), (0.5, 2.0, 1.0), (1.0, 2.0, 1.0)]
    rows = [_row(i + 1, p) for i, p in enumerate(pos)]
    with pytest.raises(InputError, match="kink") as exc:
        Track.from_nl2_csv(_write(tmp_path, rows))
    assert exc.value.where == "row 4"


def test_tab_separated_without_final_newline(tmp_path):
    rows = [r.replace(",", "\t") for r in _straight_rows()]
    tr = Track.from_nl2_csv(_write(tmp_path, rows, HEADER.replace(",", "\t")))
    assert tr.length == pytest.approx(2.5, abs=1e-9)


def test_from_file_unknown_suffix(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("{}")
    with pytest.raises(InputError, match="unknown track file type"):
        Track.from_file(p)


# ------------------------------------------------------------------- TOML / elements
def _toml(tmp_path, text):
    p = tmp_path / "t.toml"
    p.write_text(text)
    return p


GOOD = """
[[elements]]
type = "straight"
length = 10.0
[[elements]]
type = "curve"
radius = 20.0
angle_deg = 90.0
bank_deg = 30.0
transition = 8.0
"""


def test_good_toml(tmp_path):
    tr = Track.from_file(_toml(tmp_path, GOOD))
    assert tr.length == pytest.approx(10 + 20 * np.pi / 2 + 8, rel=1e-12)


@pytest.mark.parametrize("text, where, match", [
    (GOOD.replace("radius = 20.0", "radius = -20.0"), "elements[1].radius",
     r"out of range \(0, inf\) \[m\]"),
    (GOOD.replace("length = 10.0", "length = 0.0"), "elements[0].length",
     r"out of range \(0, inf\) \[m\]"),
    (GOOD.replace('type = "curve"', 'type = "zero_g_stall"'), "elements[1].type",
     "unknown element"),
    (GOOD.replace("bank_deg = 30.0", "banking = 30.0"), "elements[1].banking", "unknown key"),
    (GOOD.replace("transition = 8.0", "transition = 80.0"), "elements[1].transition",
     "longer than the turn"),
    (GOOD.replace("angle_deg = 90.0", 'angle_deg = "ninety"'), "elements[1].angle_deg",
     "expected a number"),
    ("colour = 'red'\n" + GOOD, "colour", "unknown key"),
    (GOOD.replace("radius = 20.0\n", ""), "elements[1].radius", "missing key"),
])
def test_bad_toml(tmp_path, text, where, match):
    p = _toml(tmp_path, text)
    with pytest.raises(InputError, match=match) as exc:
        Track.from_file(p)
    assert exc.value.where == where
    assert exc.value.source == str(p)


def test_invalid_toml_syntax(tmp_path):
    with pytest.raises(InputError, match="not valid TOML"):
        Track.from_file(_toml(tmp_path, "[[elements]\ntype="))


def test_closed_that_does_not_close(tmp_path):
    with pytest.raises(InputError, match="does not close") as exc:
        Track.from_file(_toml(tmp_path, "closed = true\n" + GOOD))
    assert exc.value.where == "closed"


def test_bad_drive(tmp_path):
    text = GOOD + '[[drive]]\nkind = "catapult"\ns_start = 0.0\ns_end = 5.0\nspeed = 1.0\nforce = 1.0\n'
    with pytest.raises(InputError, match="catapult") as exc:
        Track.from_file(_toml(tmp_path, text))
    assert exc.value.where == "drive[0].kind"
    text = GOOD + '[[drive]]\nkind = "lift"\nelement = "nope"\nspeed = 1.0\nforce = 1.0\n'
    with pytest.raises(InputError, match="nope"):
        Track.from_file(_toml(tmp_path, text))


def test_drive_section_by_element(tmp_path):
    text = GOOD.replace('type = "curve"', 'type = "curve"\nname = "bend"') + (
        '[[drive]]\nkind = "brake"\nelement = "bend"\nspeed = 2.0\nforce = 5e4\n')
    tr = Track.from_file(_toml(tmp_path, text))
    assert tr.drives == [DriveSection("brake", 10.0, tr.length, 2.0, 5e4, "brake0")]


def test_drive_section_validates():
    with pytest.raises(InputError, match="s_end"):
        DriveSection("lift", 5.0, 5.0, 3.0, 1e4, "x")
    with pytest.raises(InputError, match="force"):
        DriveSection("lift", 0.0, 5.0, 3.0, 0.0, "x")


def test_wrap_open_track_raises_with_range():
    tr = Track.straight(10.0)
    with pytest.raises(InputError, match=r"s = 12.5 m outside .*\[0, 10\]"):
        tr.position(12.5)
    assert Track.circle(10.0).wrap(2 * np.pi * 10.0 + 1.0) == pytest.approx(1.0, abs=1e-9)


def test_rail_keywords_validated():
    with pytest.raises(InputError) as exc:
        Track.straight(10.0, gauge=-1.0)
    assert exc.value.where == "gauge"
    tr = Track.straight(10.0, gauge=1.2, rail_offset=0.1, rail_radius=0.03)
    np.testing.assert_allclose(tr.rail_axis(1.0, "left"), [1.0, 0.6, 0.1], atol=1e-12)
    np.testing.assert_allclose(tr.rail_axis(1.0, "right"), [1.0, -0.6, 0.1], atol=1e-12)


def test_cli_track_command(tmp_path, capsys):
    from coaster_exudyn.cli import main
    assert main(["track", str(ROOT / "tracks" / "demo.toml"),
                 "--out", str(tmp_path)]) == 0
    assert len(list(tmp_path.glob("*.png"))) == 4
    assert main(["track", str(RECORDING), "--out", str(tmp_path)]) == 2
    assert "missing columns" in capsys.readouterr().err
