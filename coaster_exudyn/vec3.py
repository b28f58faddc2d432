"""3-vector helpers: numpy on arrays of vectors, numba on stack tuples.

Two forms, one home:

- numpy (rows of vectors, any leading shape): :func:`unit`;
- compiled (``numba.njit``, ``inline="always"``) on 3-tuples and row-major
  9-tuples for matrices: :func:`cross`, :func:`dot`, :func:`add`,
  :func:`sub`, :func:`scale`, :func:`mv`, :func:`mm`, :func:`row3`, and
  :func:`cross_into` writing into an array. Tuples stay on the stack, so a
  kernel that uses them allocates nothing (small arrays cost ~0.1 us each
  and dominated the contact kernel's time, see :mod:`coaster_exudyn.contact.kernel`).

numba caches machine code per source file: a kernel that inlines these keeps
its old code after an edit here; run ``make clean-numba`` then.
"""
from __future__ import annotations

import numpy as np
from numba import njit


def unit(v):
    """``v`` divided by its norm along the last axis [-]."""
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@njit(cache=True, error_model="numpy", inline="always")
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, error_model="numpy", inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model="numpy", inline="always")
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, error_model="numpy", inline="always")
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, error_model="numpy", inline="always")
def scale(a, k):
    return (a[0] * k, a[1] * k, a[2] * k)


@njit(cache=True, error_model="numpy", inline="always")
def mv(R, v):
    """R v for a row-major 9-tuple R."""
    return (R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
            R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
            R[6] * v[0] + R[7] * v[1] + R[8] * v[2])


@njit(cache=True, error_model="numpy", inline="always")
def mm(A, B):
    """A B for row-major 9-tuples."""
    return (A[0] * B[0] + A[1] * B[3] + A[2] * B[6], A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
            A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
            A[3] * B[0] + A[4] * B[3] + A[5] * B[6], A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
            A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
            A[6] * B[0] + A[7] * B[3] + A[8] * B[6], A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
            A[6] * B[2] + A[7] * B[5] + A[8] * B[8])


@njit(cache=True, error_model="numpy", inline="always")
def row3(a, i):
    return (a[i], a[i + 1], a[i + 2])


@njit(cache=True, error_model="numpy", inline="always")
def cross_into(a, b, out):
    """out[:] = a x b for arrays (or tuples) a, b and an array ``out`` (3,)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
