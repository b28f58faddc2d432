"""RealOptions rejects values that would otherwise surface as nan forces mid-run."""
import math

import pytest

from coaster_exudyn.errors import InputError
from coaster_exudyn.real.builder import RealOptions


@pytest.mark.parametrize("field, value", [
    ("v_eps", 0.0), ("v_eps", -0.1), ("v_eps", math.nan), ("v_eps", "0.1"),
    ("contact_stiffness_scale", 0.0), ("contact_stiffness_scale", math.inf),
    ("gravity", (0.0, -9.81)), ("gravity", (0.0, 0.0, math.nan)), ("gravity", "down"),
])
def test_bad_options_name_the_field(field, value):
    with pytest.raises(InputError) as err:
        RealOptions(**{field: value})
    assert f"RealOptions.{field}" in str(err.value)


def test_good_options_pass():
    opts = RealOptions(v_eps=1, contact_stiffness_scale=10.0, gravity=[0.0, 0.0, -9.81])
    assert opts.v_eps == 1 and opts.contact_stiffness_scale == 10.0
