"""Start-up cost: the study machinery imports no heavy module it does not use yet.

Every ``coaster-exudyn study`` process imports the CLI and the study
machinery and resolves the study's cases before any case runs (a spawned or
Dask worker imports the machinery too). On the 2-core bench machine
``python -X importtime`` gave scipy.signal 1.7 s (it pulls in scipy.stats,
scipy.optimize, scipy.interpolate, ...), scipy.optimize 1.3 s;
matplotlib.figure took 1.1 s and Exudyn with the contact kernel 0.7 s. With
them imported at module level, process start to the resolved cases of a
4-case study like this one took 3.2 s wall (2.5 s CPU), without them 1.1 s
(0.8 s CPU; best of 10, load average 3-5). A case imports scipy and Exudyn
when it runs (its analysis needs them), matplotlib only if it draws figures.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

from conftest import ROOT
from test_study import _files

# numba stays: the train's contact-law parameter ranges live with their
# numba kernels (contact/), and the track uses vec3's
LAZY = ("scipy.signal", "scipy.stats", "scipy.optimize", "scipy.interpolate",
        "scipy.integrate", "scipy.ndimage", "matplotlib", "xarray", "dask", "distributed",
        "tqdm", "exudyn")

PROBE = """
import json, sys
import coaster_exudyn.app.execution, coaster_exudyn.app.study, coaster_exudyn.cli
coaster_exudyn.cli.build_parser()
imported = sorted(m for m in {lazy!r} if m in sys.modules)
from coaster_exudyn.app.study import Study
specs = Study.from_file({study!r}).resolve({out!r})
print(json.dumps(dict(imported=imported, resolved=len(specs),
                      after_resolve=sorted(m for m in {lazy!r} if m in sys.modules))))
"""


def test_study_machinery_and_resolve_import_no_heavy_module(tmp_path):
    study = _files(tmp_path / "study")
    code = PROBE.format(lazy=LAZY, study=str(study), out=str(tmp_path / "out"))
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["resolved"] == 4
    assert got["imported"] == [], "importing the CLI and the study machinery"
    assert got["after_resolve"] == [], "resolving a study's cases"
