"""The self-excitation atlas (GitHub issue 28): stationary rides, two stability
measures that must agree, critical-speed search.

- :mod:`.wheelset`: the known answer, an elastically held wheelset's hunting
  speed (Wickens 1965) found by both measures;
- :mod:`.critical`: least damped poles, mode families across a sweep,
  bisection of sigma = 0;
- :mod:`.ride`: constant-speed rides (s_z = s0 + v t) on a straight for the
  real system.

Layer: above ``real`` and ``analysis`` (it drives ``real.simulate`` and
``real.linearize``), beside ``app``.
"""
