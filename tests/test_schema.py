"""The one input reader (coaster_exudyn.schema) and the readers that use it:
every error names the file, the dotted key and the allowed range with its unit."""
import math

import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.schema import Range, Reader, check_keys, check_number


def test_range_text_states_bounds_openness_and_unit():
    assert str(Range(0.0, 1.0, lo_open=True, unit="[-]")) == "(0, 1] [-]"
    assert str(Range(0.0, math.inf, unit="[m/s]")) == "[0, inf) [m/s]"
    assert str(Range(-0.05, 0.05, hi_open=True)) == "[-0.05, 0.05)"


def test_range_contains_respects_open_bounds_and_rejects_nan():
    r = Range(0.0, 1.0, lo_open=True)
    assert not r.contains(0.0) and r.contains(1.0) and r.contains(1e-300)
    assert not r.contains(math.nan) and not Range().contains(math.inf)


def test_check_number_rejects_bools_strings_and_out_of_range():
    rng = Range(0.0, 2.0, unit="[m]")
    assert check_number(1, rng) == 1.0 and isinstance(check_number(1, rng), float)
    for bad in (True, "1.0", None, [1.0]):
        with pytest.raises(InputError, match=r"expected a number in \[0, 2\] \[m\]"):
            check_number(bad, rng, "f.toml", "a.b")
    with pytest.raises(InputError) as err:
        check_number(3.0, rng, "f.toml", "a.b")
    assert err.value.source == "f.toml" and err.value.where == "a.b"
    assert str(err.value) == "f.toml: a.b: value 3.0 out of range [0, 2] [m]"


def test_reader_unknown_key_names_the_dotted_path():
    r = Reader({"gauge": 1.1, "gauj": 1.0}, "rail", "t.toml")
    assert r.number("gauge", Range(0.3, 3.0)) == 1.1
    with pytest.raises(InputError) as err:
        r.done()
    assert err.value.where == "rail.gauj" and "allowed keys: ['gauge']" in str(err.value)


def test_reader_with_keys_reports_an_unknown_key_before_a_missing_one():
    with pytest.raises(InputError) as err:
        Reader({"masss": 4.5}, "wheel", "t.toml", keys={"mass", "radius"})
    assert err.value.where == "wheel.masss" and "allowed keys: ['mass', 'radius']" in str(err.value)
    r = Reader({"mass": 4.5}, "wheel", "t.toml", keys={"mass"})
    assert r.number("mass") == 4.5 and r.number("radius", default=0.1) == 0.1
    with pytest.raises(RuntimeError, match="radius"):     # asked for an undeclared key
        r.done()


def test_reader_defaults_missing_keys_and_types():
    r = Reader({"n": 3, "flag": 1}, "", "t.toml")
    assert r.number("x", Range(0.0, 1.0), default=0.5) == 0.5     # absent: the default
    with pytest.raises(InputError, match="missing key") as err:
        r.number("y", Range(0.0, 1.0))
    assert err.value.where == "y"
    assert r.integer("n", 1, 5) == 3
    with pytest.raises(InputError, match="expected true or false"):
        r.boolean("flag")                                           # 1 is not a bool
    with pytest.raises(InputError, match=r"not one of \['a', 'b'\]"):
        Reader({"s": "c"}, "t", None).string("s", {"a", "b"})


def test_check_keys_needs_a_table():
    with pytest.raises(InputError, match="expected a table") as err:
        check_keys([1, 2], {"a"}, "s.toml", "ride")
    assert err.value.where == "ride"
    with pytest.raises(InputError) as err:
        check_keys({"a": 1, "b": 2}, {"a"}, "s.toml", "ride")
    assert err.value.where == "ride.b"


def test_scenario_numbers_state_range_and_unit():
    """The scenario file is read by the schema reader: 'must be > 0' became
    the range with its unit."""
    from coaster_exudyn.app.scenario_file import ScenarioReader
    with pytest.raises(InputError) as err:
        ScenarioReader({"step": -1e-3}, "solver", "s.toml").ranged("step")
    assert err.value.where == "solver.step"
    assert "out of range (0, inf) [s]" in str(err.value)
    with pytest.raises(InputError, match=r"\[0, 1\) \[-\]"):
        ScenarioReader({"overlap": 1.0}, "analysis", "s.toml").ranged("overlap")


def test_limits_table_errors_state_range_and_unit():
    from coaster_exudyn.analysis.assessment import AssessmentLimits
    import tomllib
    from coaster_exudyn.analysis.assessment import default_limits_path
    data = tomllib.loads(default_limits_path().read_text())
    data["assessment"]["lowpass_hz"] = -5.0
    with pytest.raises(InputError) as err:
        AssessmentLimits.from_dict(data, source="limits.toml")
    assert err.value.where == "assessment.lowpass_hz"
    assert "out of range (0, 1000] [Hz]" in str(err.value)
    data = tomllib.loads(default_limits_path().read_text())
    data["assessment"]["colour"] = 1
    with pytest.raises(InputError) as err:
        AssessmentLimits.from_dict(data, source="limits.toml")
    assert err.value.where == "assessment.colour" and err.value.source == "limits.toml"
