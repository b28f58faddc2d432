"""The package's JSON files are JSON (RFC 8259): no bare NaN or Infinity,
which JavaScript's JSON.parse and jq refuse (the README walk found an
interrupted run's summary.json with "t_start": NaN)."""
import json
import math

import numpy as np

from coaster_exudyn import jsonfile


def strict_loads(text):
    """json.loads that refuses the non-standard constants, as other readers do."""
    def refuse(name):
        raise ValueError(f"not JSON: {name}")
    return json.loads(text, parse_constant=refuse)


def test_non_finite_numbers_are_null_and_numpy_values_plain():
    data = {"t_start": math.nan, "inf": -math.inf, "a": np.array([1.0, np.nan]),
            "x": np.float64(2.5), "n": np.int64(3), "b": np.bool_(True), "t": (1, 2.0),
            "nested": [{"v": float("nan")}], "path": object}
    back = strict_loads(jsonfile.dumps(data))
    assert back["t_start"] is None and back["inf"] is None
    assert back["a"] == [1.0, None] and back["nested"] == [{"v": None}]
    assert back["x"] == 2.5 and back["n"] == 3 and back["b"] is True and back["t"] == [1, 2.0]
    assert back["path"] == str(object)
    assert math.isnan(jsonfile.number(back["t_start"])) and jsonfile.number(back["x"]) == 2.5


def test_an_unjudged_scenario_result_saves_and_loads_its_missing_window(tmp_path):
    from coaster_exudyn.app.scenario_result import ScenarioResult
    path = ScenarioResult(name="x", interrupted=True).save(tmp_path)   # t_start, duration NaN
    saved = strict_loads(path.read_text())
    assert saved["t_start"] is None and saved["duration"] is None
    loaded = ScenarioResult.load(tmp_path)
    assert math.isnan(loaded.t_start) and math.isnan(loaded.duration)
