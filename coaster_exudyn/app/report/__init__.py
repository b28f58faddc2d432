"""The ride report: one self-contained HTML file a ride engineer can sign.

``write_report(directory)`` reads a saved real-system run (a directory with
``arrays.npz`` and ``metadata.json``, see :class:`~coaster_exudyn.real.results.RideResult`),
the ``real/`` directory of a scenario run (one run per contact case), or a
study (runs below it, one scenario directory per case) and writes
``report.html``. The page reads top down in the order an engineer signs it:

1. the verdict (:func:`coaster_exudyn.analysis.verdict.judge` over every
   assessment; a stalled ideal ride or a failed run is a failure shown
   here) and the worst findings, before any figure;
2. the worst findings marked on the track's plan and elevation;
3. the assessments: the whole ride of the ideal (rigid) train, from the
   scenario's ``ideal/ideal_ride.npz``, and the window of each real run,
   each with its worst case per rule and per seat (the full table of every
   rule and seat folded in ``<details>``);
4. traceability: package and Exudyn versions, dates, the scenario, train,
   track and limits files by name with SHA-256 content hashes (as read now
   and, when the run recorded them, as recorded);
5. per real run the seat g-loads, restraint-class areas, vibration (real
   minus ideal, in mg) and ISO 2631-1 comfort values with the standard's
   comfort words; ride plots identical across the runs are shown once;
6. the limits table with its sources.

A study case's runs are judged on the track and train the case ran on: the
overrides its ``case.json`` records are applied to the files the run names.

The modules, one idea each:

- :mod:`.reading`: the runs below a directory, each with its track and
  train, the scenario's summary and the study case's record, each file
  through its one reader;
- :mod:`.cases`: one real run's assessment, vibration and comfort values;
- :mod:`.scenarios`: one scenario's runs, whole ride, failures and verdict;
- :mod:`.markup`: HTML cells, tables, the verdict box, embedded figures;
- :mod:`.sections`: the tables and sections of an assessment and of a run;
- :mod:`.trace`: traceability (versions, SHA-256 of the inputs) and limits;
- :mod:`.page`: the page in order and :func:`write_report`.
"""
from __future__ import annotations

from .cases import (BANDS_HZ, ISO_COMFORT, PSD_SEGMENT_S, CaseReport, analyse_case,
                    comfort_words, seat_vibration)
from .page import report_with_verdict, write_report
from .reading import find_runs, load_run
from .scenarios import IDEAL_LABEL, ScenarioReport, ideal_assessment
from .trace import sha256_file

__all__ = ["BANDS_HZ", "CaseReport", "IDEAL_LABEL", "ISO_COMFORT", "PSD_SEGMENT_S",
           "ScenarioReport", "analyse_case", "comfort_words", "find_runs", "ideal_assessment",
           "load_run", "report_with_verdict", "seat_vibration", "sha256_file", "write_report"]
