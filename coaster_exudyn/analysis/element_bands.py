"""Band RMS per track element: where along the track the train shakes.

Per element: the band signals of the band RMS
(:func:`coaster_exudyn.analysis.signals.dct_band_signals`, basis k at
k fs / (2 N) Hz; the even extension has no jump at the record ends), an
exact orthogonal partition: the per-band signals add up to the signal and
their energies add up to its energy. Each sample of car c is assigned to the
element that contains the car's station (its central point s_c from the
ideal kinematics when a train is given, else the front axle's s_z), and the
band RMS of an element is the RMS of the band signal over those samples. So
the elements' mean squares weighted by their dwell times (plus the samples
outside every element) add up to the whole record's band mean square.

:func:`coaster_exudyn.analysis.vibration.relative_vibration` applies this to
the vibration of a ride.
"""
from __future__ import annotations

import numpy as np

from .signals import dct_band_signals
from ..errors import InputError
from ..tracks.track import element_index


def element_of_station(stations, extents: dict) -> np.ndarray:
    """Index into ``list(extents)`` of the element containing each station
    (the rule of :func:`coaster_exudyn.tracks.track.element_index`: [s0, s1)
    half-open, overlaps to the element that starts first), -1 outside every
    element. Stations are not wrapped here (:func:`car_stations` wraps them)."""
    return element_index(stations, extents)


def element_band_rms(band_signals, element_index, n_elements: int):
    """RMS of each band signal over the samples of each element, per car.

    Parameters
    ----------
    band_signals : array_like, shape (n_bands, ns, n_cars, 3)
    element_index : array_like of int, shape (ns, n_cars)
        Element of each car at each sample (-1: none).
    n_elements : int

    Returns
    -------
    rms : numpy.ndarray, shape (n_elements, n_bands, n_cars, 3)
        [unit]; NaN where a car has no sample on the element.
    samples : numpy.ndarray of int, shape (n_elements, n_cars)
    """
    b = np.asarray(band_signals, dtype=float)
    idx = np.asarray(element_index)
    n_cars = b.shape[2]
    rms = np.full((n_elements, b.shape[0], n_cars, 3), np.nan)
    samples = np.zeros((n_elements, n_cars), dtype=int)
    for e in range(n_elements):
        for c in range(n_cars):
            sel = idx[:, c] == e
            samples[e, c] = int(sel.sum())
            if samples[e, c]:
                rms[e, :, c, :] = np.sqrt(np.mean(b[:, sel, c, :] ** 2, axis=1))
    return rms, samples


def car_stations(result, track, train=None) -> tuple[np.ndarray, str]:
    """Station of every car at every sample [m], wrapped on closed tracks.

    With ``train`` the ideal kinematics' car central points s_c at the
    result's s_z; without it the front axle's s_z for every car.

    Returns
    -------
    stations : numpy.ndarray, shape (nt, n_cars)
    kind : str
        ``"car_central_point"`` or ``"front_axle"``.
    """
    s_z = np.asarray(result.s_z, dtype=float)
    n_cars = np.asarray(result.car_acc).shape[1]
    if train is None:
        s = np.repeat(s_z[:, None], n_cars, axis=1)
        kind = "front_axle"
    else:
        from ..ideal.kinematics import solve_kinematics
        s = np.asarray(solve_kinematics(track, train, s_z).s_c, dtype=float)
        if s.shape != (s_z.size, n_cars):
            raise InputError(f"train has {s.shape[1]} cars, the result {n_cars}",
                             where="train")
        kind = "car_central_point"
    if track.closed:
        s = np.mod(s, track.length)
    return s, kind


def band_rms_by_element(element_extents, stations, t, shape, tu, signal, fs, edges):
    """The per-element part of a vibration analysis.

    Parameters
    ----------
    element_extents : mapping of str to (float, float) or None
        Element name -> [s0, s1) [m]; empty or None: no elements.
    stations : array_like, shape ``shape`` (nt, n_cars)
        Station of each car at the sample times ``t`` [s] [m].
    shape : tuple
        (nt, n_cars) of the analysed record as given.
    tu : numpy.ndarray or None
        The uniform clock the signal was resampled to [s] (None: not resampled).
    signal : numpy.ndarray, shape (ns, n_cars, 3)
        The analysed signal on the uniform clock [g].
    fs : float
        Its sample rate [Hz].
    edges : sequence of (lo, hi)
        Half-open bands [Hz].

    Returns
    -------
    names : tuple of str
    extents : numpy.ndarray, shape (n_elements, 2) [m]
    rms : numpy.ndarray, shape (n_elements, n_bands, n_cars, 3) [g]
    samples : numpy.ndarray of int, shape (n_elements, n_cars)
    """
    if not element_extents:
        return ((), np.zeros((0, 2)), np.zeros((0, len(edges)) + signal.shape[1:]),
                np.zeros((0, signal.shape[1]), dtype=int))
    if stations is None:
        raise InputError("element_extents need the stations of the cars", where="stations")
    st = np.asarray(stations, dtype=float)
    if st.shape != shape:
        raise InputError(f"stations must have shape {shape}, got {st.shape}",
                         where="stations")
    if tu is not None:
        st = np.column_stack([np.interp(tu, t, st[:, c]) for c in range(st.shape[1])])
    names = tuple(str(k) for k in element_extents)
    extents = np.array([tuple(map(float, v)) for v in element_extents.values()])
    idx = element_of_station(st, dict(zip(names, map(tuple, extents))))
    rms, samples = element_band_rms(dct_band_signals(signal, fs, edges, axis=0),
                                    idx, len(names))
    return names, extents, rms, samples
