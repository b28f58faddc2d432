"""Progress lines of one run (``app.control.RunProgress``) when stderr is not a terminal.

The plain lines are what a batch job's log shows: a line every 10 % of
the simulated time with elapsed and remaining wall time, nothing with
``quiet``, and the callback's return value stops the run once a stop is
requested.
"""
import re

from coaster_exudyn.app.control import RunProgress, StopRequest


def _lines(err):
    return [ln for ln in err.splitlines() if ln.strip()]


def test_plain_lines_every_tenth_with_a_finite_time_left(capsys):
    p = RunProgress("case")
    for k in range(101):                  # t = 0 .. 2 s in 0.02 s
        assert p(0.02 * k, 2.0, 100.0 + k) is True
    lines = _lines(capsys.readouterr().err)
    # one line at t = 0 and one per 10 % after it (0.2 s apart): 11
    assert len(lines) == 11, lines
    assert "starting" in lines[0] and "nan" not in lines[0]
    for ln in lines[1:]:
        m = re.search(r"~(\d+) s left", ln)
        assert m is not None, ln          # a number, not nan or inf
    assert "t = 2.000 / 2.000 s" in lines[-1] and "~0 s left" in lines[-1]


def test_quiet_prints_nothing(capsys):
    p = RunProgress("case", quiet=True)
    for k in range(11):
        p(0.1 * k, 1.0, 0.0)
    assert capsys.readouterr().err == ""


def test_a_requested_stop_ends_the_run(capsys):
    stop = StopRequest()
    p = RunProgress("case", stop=stop, quiet=True)
    assert p(0.1, 1.0, 0.0) is True
    stop.request()
    assert p(0.2, 1.0, 0.0) is False


def test_a_stop_file_ends_the_run(tmp_path):
    f = tmp_path / "STOP"
    stop = StopRequest(f)
    p = RunProgress("case", stop=stop, quiet=True)
    assert p(0.1, 1.0, 0.0) is True
    f.write_text("stop\n")
    stop._next_poll = 0.0                 # poll now instead of after STOP_POLL_S
    assert p(0.2, 1.0, 0.0) is False
