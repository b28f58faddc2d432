"""Modal damping of linear(ized) systems and the stability map along a track.

For M q'' + D q' + K q = 0 the first-order system x' = A x, x = (q, q'),
has A = [[0, I], [-M^-1 K, -M^-1 D]]. Each eigenvalue lambda = -zeta w_n +-
j w_n sqrt(1 - zeta^2) gives

- damping ratio zeta = -Re(lambda) / |lambda| [-] (negative: growing mode,
  i.e. self-excitation; 1 for a real negative eigenvalue),
- damped natural frequency f_d = |Im(lambda)| / (2 pi) [Hz] (the frequency
  an oscillation is seen at; 0 for a real eigenvalue),
- undamped natural frequency f_n = |lambda| / (2 pi) [Hz].

Rigid-body (zero) modes have no damping ratio and are skipped: an eigenvalue
counts as zero when |lambda| <= rigid_tol * max(1, max |lambda|), with
rigid_tol = 1e-6 by default (relative to the largest eigenvalue, so it
scales with the stiffness of the model; a rigid-body mode is a defective
double zero eigenvalue (Jordan block) whose computed value carries round-off
of order sqrt(eps) * max|lambda| = 1.5e-8 * max|lambda|, below this).

The linearization of the Exudyn model about the ideal trajectory is done
elsewhere; here are the eigen-analysis on matrices and the map over track
stations, in the spirit of the paper's question of self-excitability.

References
----------
.. [1] L. Meirovitch, "Fundamentals of Vibrations", McGraw-Hill, 2001,
   ch. 2 and 7 (damping ratio, state-space eigenvalue problem).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ..errors import InputError

RIGID_TOL = 1e-6
"""Relative threshold below which an eigenvalue is a rigid-body mode [-]."""


def first_order_matrix(M, D, K) -> np.ndarray:
    """State matrix A of M q'' + D q' + K q = 0 with x = (q, q').

    Parameters
    ----------
    M, D, K : array_like, shape (n, n)
        Mass [kg], damping [N s/m], stiffness [N/m] (or generalized units).

    Returns
    -------
    numpy.ndarray, shape (2n, 2n)
        A [1/s].
    """
    M, D, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, D, K))
    n = M.shape[0]
    for name, x in (("M", M), ("D", D), ("K", K)):
        if x.shape != (n, n):
            raise InputError(f"{name} must be ({n}, {n}), got {x.shape}",
                             where=name)
    with warnings.catch_warnings():
        warnings.simplefilter("error", linalg.LinAlgWarning)
        try:
            lu = linalg.lu_factor(M)
        except (linalg.LinAlgError, linalg.LinAlgWarning, ValueError) as exc:
            raise InputError(f"M is singular: {exc}", where="M") from exc
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -linalg.lu_solve(lu, K)
    A[n:, n:] = -linalg.lu_solve(lu, D)
    return A


def eigenvalues(A=None, M=None, D=None, K=None) -> np.ndarray:
    """Eigenvalues [1/s] of A, or of the first-order form of (M, D, K)."""
    if A is None:
        if M is None or K is None:
            raise InputError("give A, or M, K (and D)", where="A")
        n = np.atleast_2d(M).shape[0]
        A = first_order_matrix(M, np.zeros((n, n)) if D is None else D, K)
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.shape[0] != A.shape[1]:
        raise InputError(f"A must be square, got {A.shape}", where="A")
    return linalg.eigvals(A)


@dataclass(frozen=True)
class ModalDamping:
    """Damping of the non-rigid modes, sorted by damping ratio.

    Attributes
    ----------
    eigenvalues : numpy.ndarray of complex
        Non-rigid eigenvalues with Im >= 0 (one of each conjugate pair) [1/s].
    zeta : numpy.ndarray
        Damping ratios -Re/|lambda| [-], ascending.
    damped_frequency_hz : numpy.ndarray
        |Im(lambda)| / 2 pi [Hz].
    natural_frequency_hz : numpy.ndarray
        |lambda| / 2 pi [Hz].
    n_rigid : int
        Number of eigenvalues skipped as rigid-body modes.
    """

    eigenvalues: np.ndarray
    zeta: np.ndarray
    damped_frequency_hz: np.ndarray
    natural_frequency_hz: np.ndarray
    n_rigid: int

    @property
    def least_zeta(self) -> float:
        """Least damping ratio [-] (nan when all modes are rigid)."""
        return float(self.zeta[0]) if self.zeta.size else float("nan")

    @property
    def least_damped_frequency_hz(self) -> float:
        """Damped natural frequency of the least damped mode [Hz]."""
        return (float(self.damped_frequency_hz[0]) if self.zeta.size
                else float("nan"))


def modal_damping(A=None, M=None, D=None, K=None,
                  rigid_tol: float = RIGID_TOL) -> ModalDamping:
    """Damping ratios and frequencies of a linear system (module doc).

    Parameters
    ----------
    A : array_like, shape (m, m), optional
        First-order system matrix [1/s].
    M, D, K : array_like, shape (n, n), optional
        Second-order matrices, used when A is not given.
    rigid_tol : float, optional
        Relative zero-eigenvalue threshold (see :data:`RIGID_TOL`).

    Returns
    -------
    ModalDamping
    """
    lam = eigenvalues(A, M, D, K)
    mag = np.abs(lam)
    scale = max(1.0, float(mag.max())) if mag.size else 1.0
    rigid = mag <= rigid_tol * scale
    lam_f = lam[~rigid]
    # keep one of each conjugate pair; real eigenvalues are kept as they are
    lam_f = lam_f[lam_f.imag >= -1e-12 * scale]
    zeta = -lam_f.real / np.abs(lam_f)
    order = np.argsort(zeta, kind="stable")
    lam_f = lam_f[order]
    return ModalDamping(eigenvalues=lam_f, zeta=zeta[order],
                        damped_frequency_hz=np.abs(lam_f.imag) / (2 * np.pi),
                        natural_frequency_hz=np.abs(lam_f) / (2 * np.pi),
                        n_rigid=int(rigid.sum()))


def stability_map(stations, matrices_at_station, rigid_tol: float = RIGID_TOL):
    """Least damping ratio and its frequency at each track station.

    Parameters
    ----------
    stations : array_like, shape (ns,)
        Track positions s [m] (e.g. s_z of the front axle).
    matrices_at_station : callable
        ``matrices_at_station(s)`` returns either the first-order matrix A
        (ndarray) or a tuple (M, D, K) of the system linearized at s.
    rigid_tol : float, optional
        Relative zero-eigenvalue threshold.

    Returns
    -------
    s : numpy.ndarray, shape (ns,)
        Stations [m].
    least_zeta : numpy.ndarray, shape (ns,)
        Least damping ratio [-] (< 0: unstable).
    frequency_hz : numpy.ndarray, shape (ns,)
        Damped natural frequency |Im lambda| / 2 pi of that mode [Hz].
    """
    s = np.asarray(stations, dtype=float).ravel()
    zeta = np.empty(s.size)
    freq = np.empty(s.size)
    for i, si in enumerate(s):
        mats = matrices_at_station(si)
        if isinstance(mats, tuple):
            if len(mats) != 3:
                raise InputError(f"expected A or (M, D, K) at s = {si:g} m, "
                                 f"got a tuple of {len(mats)}",
                                 where="matrices_at_station")
            md = modal_damping(M=mats[0], D=mats[1], K=mats[2],
                               rigid_tol=rigid_tol)
        else:
            md = modal_damping(A=mats, rigid_tol=rigid_tol)
        zeta[i] = md.least_zeta
        freq[i] = md.least_damped_frequency_hz
    return s, zeta, freq
