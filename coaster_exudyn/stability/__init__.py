"""The self-excitation atlas (GitHub issue 28): stationary rides, two stability
measures that must agree, critical-speed search.

- :mod:`.wheelset`: the known answer, an elastically held wheelset's hunting
  speed (Wickens 1965) found by both measures;
- :mod:`.critical`: least damped poles, mode families across a sweep,
  bisection of sigma = 0;
- :mod:`.ride`: constant-speed rides (s_z = s0 + v t) on a straight for the
  real system;
- :mod:`.spectral`: temporal or spatial, the spectral peaks of a section
  ridden at several speeds classed fixed-frequency or fixed-wavelength.

The frozen map's missing ride-frame terms are in
:mod:`coaster_exudyn.real.ride_frame` (the real layer, for ``linearize_at``).

Layer: above ``real`` and ``analysis`` (it drives ``real.simulate`` and
``real.linearize``), beside ``app``.
"""
