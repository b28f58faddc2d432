"""Which code ran: a run records the package's git commit, the report shows
it (the README walk: the report said only "run with 0.1.0", the version of
every commit between releases)."""
import subprocess

import pytest

from conftest import ROOT


def test_source_revision_is_the_checkouts_commit():
    from coaster_exudyn.revision import source_revision
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    source_revision.cache_clear()       # asked now, as the git calls below are
    rev = source_revision()
    assert rev.split(" ")[0] == head and len(head) == 40
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                            "coaster_exudyn"],
                           capture_output=True, text=True).stdout.strip()
    assert rev.endswith(" (modified)") == bool(dirty)


def test_the_report_names_the_commit_of_the_run_and_of_the_report(tmp_path):
    from types import SimpleNamespace

    from coaster_exudyn.analysis.assessment import AssessmentLimits, default_limits_path
    from coaster_exudyn.app.report.trace import trace_rows
    from coaster_exudyn.revision import source_revision

    def scenario(meta):
        case = SimpleNamespace(result=SimpleNamespace(metadata=meta), run_dir=tmp_path)
        return SimpleNamespace(name="s", cases=[case], summary={})
    L = AssessmentLimits.from_file(default_limits_path())
    rows = trace_rows([scenario(dict(coaster_exudyn="0.1.0", coaster_exudyn_revision="abc123"))],
                      L, "now")
    assert rows[0][0] == "coaster-exudyn" and "run with 0.1.0 (git abc123)" in rows[0][1]
    rev = source_revision()
    assert rows[0][1].endswith("report by 0.1.0" + (f" (git {rev})" if rev else ""))
    # a run saved before runs recorded it says so
    rows = trace_rows([scenario(dict(coaster_exudyn="0.1.0"))], L, "now")
    assert "run with 0.1.0 (git not recorded)" in rows[0][1]
