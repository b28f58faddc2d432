"""Scenarios as data: the public names of the scenario modules in one place.

A scenario file (:mod:`.scenario_file`: :class:`Scenario`, its schema and
reader) is run by :func:`run_scenario` (:mod:`.scenario_run`: ideal ride,
real system per contact case, analysis, verdict), which returns a
:class:`ScenarioResult` (:mod:`.scenario_result`) that saves to and loads
from one directory; the run's figures are :mod:`.scenario_figures`'. The
package imports from those modules; this one is for users and scripts
(``from coaster_exudyn.app.scenario import Scenario, run_scenario``).
"""
from __future__ import annotations

from .scenario_file import CASES, KINDS, RANGES, VIBRATION_SIGNALS, Scenario
from .scenario_result import STATUSES, CaseOutcome, ScenarioResult
from .scenario_run import (IDEAL_LABEL, assess_ideal_ride, assess_real_run, build_deviation,
                           run_scenario, stall_text)

__all__ = ["CASES", "KINDS", "RANGES", "VIBRATION_SIGNALS", "Scenario", "STATUSES",
           "CaseOutcome", "ScenarioResult", "IDEAL_LABEL", "assess_ideal_ride",
           "assess_real_run", "build_deviation", "run_scenario", "stall_text"]
