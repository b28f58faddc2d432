"""ISO 2631-1 weightings against independently published reference values.

ISO 8041 specifies each weighting's value at its reference frequency; for Wd
(and the other whole-body weightings) that is 100 rad/s (15.915 Hz), where
the published value is 0.1261 (as listed, e.g., in ZETLAB's documentation
of its ISO 8041 filters). The filter parameters of ISO 2631-1:1997,
"Mechanical vibration and shock - Evaluation of human exposure to whole-body
vibration", Annex A, Table A.2 (f1 0.4, f2 100, f3 = f4 2 Hz, Q4 0.63
for Wd; f3 = f4 12.5 Hz, Q4 0.63, f5 2.37, f6 3.35 Hz, Q5 = Q6 0.91 for Wk) are those of ISO 8041's Table
(reproduced in the Larson Davis HVM200 manual, Table 3.1); the value at the
reference frequency checks the whole transfer function built from them.
"""
from __future__ import annotations

import numpy as np
import pytest

from coaster_exudyn.analysis.comfort import iso2631_magnitude


def test_wd_at_the_iso8041_reference_frequency():
    f_ref = 100.0 / (2.0 * np.pi)     # [Hz]
    # the reference value is given to 4 significant digits: half a unit of
    # the last digit is the tolerance
    assert iso2631_magnitude(np.array([f_ref]), "Wd")[0] == pytest.approx(0.1261, abs=5e-5)
