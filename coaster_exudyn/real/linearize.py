"""Frozen-configuration linearization of the real system (GitHub issue 6, part 5).

The paper (Zamora Agusti and Kecskemethy, "Self-excitability of roller
coaster trains along spatial trajectories", sect. 1) notes that equilibria
lose their meaning on a track whose configuration changes quickly, and so
studies the time response. As an indicator to set beside the regions of
high PSD (its Figs. 4, 5), :func:`linearize_at` freezes the train at one
station and linearizes it there:

1. the real system is built at the ideal configuration of s_z with the ideal
   velocities for speed v (:meth:`~coaster_exudyn.real.run.RealRun.at_station`,
   :meth:`~coaster_exudyn.real.run.RealRun.build`: the same phases as
   ``simulate``);
2. optionally (``settle=True``) every wheel deflection is set to its
   quasi-static value by :meth:`~coaster_exudyn.real.run.RealRun.settle`;
   with ``loads="dalembert"`` (default) each body's gravity load is replaced
   for the settling by m (g - a_cm), a_cm the acceleration of its centre of
   mass in the ideal motion at (s_z, v, a), so the wheels carry the loads of
   the moving train (crest unloading, valley and curve loading), not those
   of the train at rest; the velocities are then reset to the ideal ones;
3. the drive is frozen at s_z (:meth:`~coaster_exudyn.real.run.RealRun.hold`,
   :meth:`~coaster_exudyn.real.drive.Drive.freeze`): its constraint
   t_CL(s_z)^T (x_fa - r_CL(s_z)) = 0 no longer depends on time;
4. Exudyn's :func:`exudyn.solver.ComputeLinearizedSystem` gives the ODE2
   mass matrix M, stiffness K = -df/dq and damping D = -df/dq_t at the
   initial state, and the constraint Jacobian C_q (see below);
5. the geometric stiffness of the constraint reactions,
   K_g = d(C_q^T lambda)/dq at the current multipliers lambda, is added by
   central differences of Exudyn's constraint Jacobian (Exudyn leaves it out);
6. M, D, K + K_g are projected onto an orthonormal basis N of the null space
   of C_q (rows of N span ker C_q, from an SVD):
   M_r = N M N^T, D_r = N D N^T, K_r = N (K + K_g) N^T.

The result is the *constraint-eliminated* second-order system
M_r y'' + D_r y' + K_r y = 0 on the n_dof = n_ode2 - rank(C_q) independent
directions y (q = q0 + N^T y to first order), not the constrained pencil.

What Exudyn's linearization does (read in exudyn/solver.py, v1.13.6,
``ComputeLinearizedSystem``; checked by the tests and by hand here)
-------------------------------------------------------------------
- It runs a ``MainSolverStatic``, whose ``InitializeSolver`` copies the
  *initial* configuration (coordinates *and* velocities) into the current
  state; M from ``ComputeMassMatrix``, K and D from
  ``ComputeJacobianODE2RHS`` with the factors (-1, 0) and (0, -1). Velocity
  terms are therefore included at the initial velocities: a spinning rigid
  body gets a gyroscopic D (measured: |D| = 0 at rest, 40 kg m^2/s at
  10 rad/s), and the contact kernel's Jacobian user function is called with
  the initial q_t, so the creep damping ~ 1/v and the creep stiffness of the
  moving wheels are in D and K (the tests compare with finite differences
  of the kernel at the ideal velocities).
- It does *not* include the derivative of the constraint forces C_q^T lambda
  with respect to q (a pendulum on a spherical joint comes out with zero
  frequency), nor the term dM/dq q'' of the mass matrix at nonzero
  acceleration, nor the time derivative of the null-space basis. Step 5 adds
  the first. The other two, with the non-stationarity of the frozen state
  itself (the train moves; the frozen drive holds it), are the limits of a
  frozen-configuration indicator: the eigenvalues describe the local,
  fast dynamics (contact modes at 5-100 Hz) over a track section the train
  passes in much less than their growth time, not a rigorous stability
  statement.
- With ``projectIntoConstraintNullspace=True`` it projects with
  ``U[:, rank:]`` of svd(C_q^T), rank from an absolute singular value
  tolerance; this module does the projection itself (after adding K_g),
  with a tolerance relative to the largest singular value.

Zero modes: the wheel rolling angles are cyclic (their angle never enters the
forces), so each wheel keeps a zero eigenvalue (without creep forces a double
zero: a free spin); :func:`~coaster_exudyn.analysis.stability.modal_damping`
skips them with its relative threshold ``RIGID_TOL``. With the drive frozen
the train has no rigid-body mode along the track.

References
----------
.. [1] A. Zamora Agusti, A. Kecskemethy, "Self-excitability of roller coaster
   trains along spatial trajectories", sect. 1 (frozen states), 2.2.
.. [2] J. Gerstmayr, Exudyn 1.13.6, exudyn/solver.py, ComputeLinearizedSystem
   and ComputeODE2Eigenvalues.
.. [3] A. G. Agundez, D. Garcia-Vallejo, E. Freire, A. Mikkola, "The
   dependent coordinates in the linearization of constrained multibody
   systems: Handling and elimination", Int. J. Mech. Sci. 268 (2024) 109036
   (projection onto the constraint null space, the lambda-Hessian term).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import exudyn as exu
import numpy as np
from scipy import linalg

from .. import G0
from ..analysis.stability import RIGID_TOL, ModalDamping, first_order_matrix, modal_damping
from ..errors import InputError
from .builder import RealOptions, front_axle_inertia
from .loads import LOADS
from .run import RealRun

NULLSPACE_RTOL = 1e-10
"""Singular values of C_q below this fraction of the largest one count as
zero [-]. Constraint Jacobian entries are O(1) (unit vectors, lever arms of
a few metres, 2 p for the Euler-parameter norms); a genuinely independent
constraint has a singular value >= ~1e-2 of the largest, while round-off
leaves ~1e-16."""

GEOMETRIC_STEP = 1e-6
"""Central-difference step [m or -] on the coordinates for K_g. Constraint
Jacobians are smooth (rotations and unit vectors): truncation ~ step^2 and
round-off ~ eps / step stay below 1e-9 relative."""


@dataclass(eq=False)
class LinearizedSystem:
    """The real system linearized at a frozen station (module doc).

    Attributes
    ----------
    M, D, K : numpy.ndarray, shape (n_dof, n_dof)
        Mass [kg, kg m^2], damping [N s/m, ...], stiffness [N/m, ...] on the
        independent coordinates y (constraints eliminated), K including the
        geometric stiffness of the constraint reactions.
    basis : numpy.ndarray, shape (n_dof, n_ode2)
        Orthonormal rows spanning ker C_q: q - q0 = basis^T y.
    M_full, D_full, K_full : numpy.ndarray, shape (n_ode2, n_ode2)
        Exudyn's unprojected ODE2 matrices (K_full without K_g).
    K_geometric : numpy.ndarray, shape (n_ode2, n_ode2)
        d(C_q^T lambda)/dq [N/m, ...] (zeros when not computed).
    constraint_jacobian : numpy.ndarray, shape (n_ae, n_ode2)
        C_q (rows of Exudyn's pure algebraic equations are zero).
    coordinates : dict
        Body name -> global ODE2 indices of its node ("front_axle", "car1",
        "car1.bogie_left", ...; "spin" -> the rolling coordinates).
    s_z, v, a : float
        Station [m], speed [m/s], acceleration [m/s^2] linearized about.
    tangential : bool
    wall_time_s : float
    """
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    basis: np.ndarray
    M_full: np.ndarray
    D_full: np.ndarray
    K_full: np.ndarray
    K_geometric: np.ndarray
    constraint_jacobian: np.ndarray
    coordinates: dict
    s_z: float
    v: float
    a: float
    tangential: bool
    wall_time_s: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def n_dof(self) -> int:
        return int(self.M.shape[0])

    def modal(self, rigid_tol: float = RIGID_TOL) -> ModalDamping:
        """Damping ratios and frequencies of the non-zero modes."""
        return modal_damping(M=self.M, D=self.D, K=self.K, rigid_tol=rigid_tol)

    def modes(self, rigid_tol: float = RIGID_TOL):
        """Non-zero eigenvalues (Im >= 0) and mode shapes on the ODE2 coordinates.

        Returns
        -------
        lam : numpy.ndarray of complex, shape (m,)
            Eigenvalues [1/s], ascending |lambda|.
        shapes : numpy.ndarray of complex, shape (n_ode2, m)
            q-part of each eigenvector mapped back, basis^T y, unit norm.
        """
        A = first_order_matrix(self.M, self.D, self.K)
        lam, vec = linalg.eig(A)
        mag = np.abs(lam)
        scale = max(1.0, float(mag.max()))
        keep = (mag > rigid_tol * scale) & (lam.imag >= -1e-12 * scale)
        lam, vec = lam[keep], vec[:self.n_dof, keep]
        order = np.argsort(np.abs(lam), kind="stable")
        shapes = self.basis.T @ vec[:, order]
        shapes /= np.linalg.norm(shapes, axis=0)
        return lam[order], shapes


def constraint_nullspace(C, rtol: float = NULLSPACE_RTOL) -> np.ndarray:
    """Orthonormal basis (as rows) of ker C for C of shape (m, n).

    Parameters
    ----------
    C : array_like, shape (m, n)
        Constraint Jacobian C_q; zero rows (Exudyn's pure algebraic
        equations) are harmless.
    rtol : float
        Relative singular value threshold (:data:`NULLSPACE_RTOL`).

    Returns
    -------
    numpy.ndarray, shape (n - rank, n)
    """
    C = np.atleast_2d(np.asarray(C, float))
    n = C.shape[1]
    if C.size == 0 or not np.any(C):
        return np.eye(n)
    _, sv, Vt = linalg.svd(C, full_matrices=True)
    rank = int((sv > rtol * sv[0]).sum())
    return Vt[rank:]


def _solver_pieces(mbs, settings):
    """(static solver, nODE2, nAE) initialized at the initial state."""
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, settings)
    return solver, solver.GetODE2size(), solver.GetAEsize()


def exudyn_linearization(mbs, geometric_stiffness: bool = True, step: float = GEOMETRIC_STEP):
    """Exudyn's ODE2 linearization at the initial state, plus C_q and K_g.

    Exudyn takes K and D of a real system's contact from its Jacobian user
    function: forward differences unless called inside
    ``handles.contact.central_differences()``, as :func:`linearize_at` does.

    Parameters
    ----------
    mbs : exudyn MainSystem, assembled
        Its *initial* configuration (coordinates, velocities, multipliers)
        is the linearization point.
    geometric_stiffness : bool
        Compute K_g = d(C_q^T lambda)/dq at the initial multipliers.
    step : float
        Central-difference step of K_g.

    Returns
    -------
    M, K, D : numpy.ndarray, shape (n, n)
        As ``ComputeLinearizedSystem`` returns them (note the order).
    C : numpy.ndarray, shape (n_ae, n)
        Constraint Jacobian C_q.
    K_g : numpy.ndarray, shape (n, n)
    """
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.staticSolver.verboseMode = 0
    M, K, D, CT = mbs.ComputeLinearizedSystem(ss, projectIntoConstraintNullspace=False,
                                              returnConstraintJacobian=True)[:4]
    M, K, D = (np.array(x, float) for x in (M, K, D))
    n = M.shape[0]
    C = np.array(CT, float).T if np.size(CT) else np.zeros((0, n))
    K_g = np.zeros((n, n))
    if geometric_stiffness and C.shape[0]:
        K_g = _geometric_stiffness(mbs, ss, n, step)
    return M, K, D, C, K_g


def _geometric_stiffness(mbs, settings, n, step):
    """d(C_q^T lambda)/dq by central differences of Exudyn's C_q [N/m, ...].

    Exudyn's ODE2 residual is M q'' - f + C_q^T lambda (the constraint force on
    the coordinates is -C_q^T lambda, see recorder.Recorder), so at fixed
    lambda the reactions add d(C_q^T lambda)/dq to K = -df/dq; the pendulum
    test fixes the sign.
    """
    sd = mbs.systemData
    init = exu.ConfigurationType.Initial
    cur = exu.ConfigurationType.Current
    lam = np.array(sd.GetAECoordinates(configuration=init), float)
    q0 = np.array(sd.GetODE2Coordinates(configuration=init), float)
    solver, n2, nae = _solver_pieces(mbs, settings)
    K_g = np.zeros((n, n))
    try:
        def reaction(q):
            sd.SetODE2Coordinates(q, configuration=cur)
            # ComputeJacobianAE adds into the stored matrix: zero it first
            solver.SetSystemJacobian(np.zeros((n2 + nae, n2 + nae)))
            solver.ComputeJacobianAE(mbs, scalarFactor_ODE2=1.0, scalarFactor_ODE2_t=0.0,
                                     scalarFactor_ODE1=0.0, velocityLevel=False)
            jac = solver.GetSystemJacobian()
            return np.asarray(jac[:n2, n2:n2 + nae], float) @ lam

        qp = q0.copy()
        for j in range(n):
            qp[j] = q0[j] + step
            rp = reaction(qp)
            qp[j] = q0[j] - step
            rm = reaction(qp)
            qp[j] = q0[j]
            K_g[:, j] = (rp - rm) / (2.0 * step)
        sd.SetODE2Coordinates(q0, configuration=cur)
    finally:
        solver.FinalizeSolver(mbs, settings)
    return K_g


def _bodies(train, handles):
    """(name, body number, node, ideal body index, CM in body axes) of every rigid body.

    The ideal body order is that of ``KinematicsSolution.names``: 3 c for
    car c (0: front axle), 3 c + 1 + side for its bogies. With the front
    axle's bogies rigid to it (``bogie_mount = "rigid"``) the front-axle body
    is the combination, CM from :func:`front_axle_inertia`; with the pitch
    joint (the train files' default) they are bodies of their own.
    """
    front_bogies = list(getattr(handles, "front_bogie_bodies", None) or [])
    fa_com = train.front_axle.com if front_bogies else front_axle_inertia(train)[1]
    out = [("front_axle", handles.front_axle_body, handles.front_axle_node, 0, fa_com)]
    for si, (side, b) in enumerate(zip(("left", "right"), front_bogies)):
        node = int(handles.mbs.GetObject(b)["nodeNumber"])
        out.append((f"front_axle.bogie_{side}", b, node, 1 + si, train.bogie_body_inertia(side)[1]))
    for i in range(train.n_cars):
        c = i + 1
        out.append((f"car{c}", handles.car_bodies[i], handles.car_nodes[i], 3 * c, train.car.com))
        for si, side in enumerate(("left", "right")):
            out.append((f"car{c}.bogie_{side}", handles.bogie_bodies[2 * i + si],
                        handles.bogie_nodes[2 * i + si], 3 * c + 1 + si,
                        train.bogie_body_inertia(side)[1]))
    return out


def _coordinates(mbs, train, handles):
    def idx(node, k):
        i0 = int(mbs.GetNodeODE2Index(node))
        return np.arange(i0, i0 + k)

    coords = {name: idx(node, 7) for name, _, node, _, _ in _bodies(train, handles)}
    coords["spin"] = np.concatenate([idx(nd, 1) for nd in handles.spin_nodes])
    return coords


def linearize_at(track, train, s_z, v, a=0.0, tangential=None, options: RealOptions | None = None, *,
                 settle=True, loads="dalembert", geometric_stiffness=True, kin=None,
                 frame_terms=None) -> LinearizedSystem:
    """Linearize the real system frozen at station s_z moving at speed v.

    Parameters
    ----------
    track, train : Track, Train
    s_z : float
        Front-axle station [m].
    v : float
        Speed ds_z/dt [m/s]; all bodies get the ideal velocities for it and
        the wheels the rolling-without-slip spin rates.
    a : float
        Acceleration d2s_z/dt2 [m/s^2] (for the d'Alembert loads).
    tangential : bool, optional
        Creep forces and rolling resistance in the linearization (the
        settling itself is always normal-contact only, as in ``simulate``;
        on a curve the creep forces then move a ride away from that state,
        see :mod:`coaster_exudyn.stability.circle`); None:
        ``options.tangential`` (default True).
    options : RealOptions, optional
        Its ``tangential`` is overridden by the argument when that is given.
    settle : bool
        Relax the wheel deflections to their quasi-static values first;
        without it the ideal configuration (zero deflections) is used.
    loads : {"dalembert", "gravity"}
        Settling loads: m (g - a_cm) of the ideal motion, or gravity alone.
    geometric_stiffness : bool
        Add d(C_q^T lambda)/dq (module doc, step 5).
    kin : KinematicsSolution, optional
        Ideal kinematics solved at the single station s_z (reused if given).
    frame_terms : callable, optional
        ``frame_terms(mbs, handles) -> (K_c, D_c, info)``: stiffness and
        damping added to K and D before the projection, ``info`` into
        ``lin.info`` (the ride frame's centrifugal and Coriolis terms,
        :func:`coaster_exudyn.real.ride_frame.linearize_in_ride_frame`).

    Returns
    -------
    LinearizedSystem
    """
    if loads not in LOADS:
        raise InputError(f"loads must be 'dalembert' or 'gravity', got {loads!r}", where="loads")
    wall0 = time.perf_counter()
    opts = options or RealOptions()
    if tangential is not None:
        opts = replace(opts, tangential=bool(tangential))
    tangential = opts.tangential
    run = RealRun.at_station(track, train, s_z, v, a, opts, kin=kin).build()
    if settle:
        # the loads set the settled state (and through it K and D); the
        # gravity loads of options.gravity are in force again afterwards
        run.settle(loads)
    run.hold()
    lin = linearize_held(run.mbs, run.handles, train, run.hold_s, v, a, tangential,
                         geometric_stiffness=geometric_stiffness, frame_terms=frame_terms)
    lin.info.update(settle=bool(settle), loads=loads, g0=G0)
    lin.wall_time_s = time.perf_counter() - wall0
    return lin


def linearize_held(mbs, handles, train, s_z, v, a, tangential, *, geometric_stiffness=True,
                   frame_terms=None) -> LinearizedSystem:
    """The linearized system of a built model whose drive is held at s_z
    and whose initial state is the one to linearize about: Exudyn's M, K, D
    and C with the contact's central differences, ``frame_terms`` (as
    :func:`linearize_at`) and the geometric stiffness added, projected onto
    the constraints' null space. ``info`` holds the sizes and the frame
    terms' own."""
    # K and D are the result here: central differences in the contact's Jacobian
    with handles.contact.central_differences():
        M, K, D, C, K_g = exudyn_linearization(mbs, geometric_stiffness=geometric_stiffness)
    extra = {}
    if frame_terms is not None:
        K_c, D_c, extra = frame_terms(mbs, handles)
        K, D = K + K_c, D + D_c
    N = constraint_nullspace(C)
    lin = LinearizedSystem(
        M=N @ M @ N.T, D=N @ D @ N.T, K=N @ (K + K_g) @ N.T, basis=N, M_full=M, D_full=D,
        K_full=K, K_geometric=K_g, constraint_jacobian=C, coordinates=_coordinates(mbs, train, handles),
        s_z=float(s_z), v=float(v), a=float(a), tangential=bool(tangential))
    lin.info = dict(n_ode2=int(M.shape[0]), n_ae=int(C.shape[0]), rank=int(M.shape[0] - N.shape[0]),
                    geometric_stiffness=bool(geometric_stiffness), **extra)
    return lin


def _ride_at(ride, s):
    """Speed and acceleration of the ideal ride at stations s (first passage)."""
    s_r = np.asarray(ride.s_z, float)
    v_r = np.asarray(ride.v, float)
    a_r = np.asarray(getattr(ride, "a", None), float) if getattr(ride, "a", None) is not None \
        else np.gradient(v_r, np.asarray(ride.t, float))
    # keep the monotone part (a stall or roll-back ends the first passage)
    grow = np.concatenate([[True], np.diff(s_r) > 0])
    stop = np.argmin(grow) if not grow.all() else len(s_r)
    s_r, v_r, a_r = s_r[:stop], v_r[:stop], a_r[:stop]
    s = np.asarray(s, float)
    if s.min() < s_r[0] or s.max() > s_r[-1]:
        raise InputError(f"stations [{s.min():g}, {s.max():g}] m are outside the ride's "
                         f"[{s_r[0]:g}, {s_r[-1]:g}] m", where="s_stations")
    return np.interp(s, s_r, v_r), np.interp(s, s_r, a_r)


def stability_along_track(track, train, ride, s_stations, tangential=None, *, options=None,
                          rigid_tol=RIGID_TOL, details=None, **linearize_kw):
    """Least damping ratio and its frequency at stations along the ride.

    Parameters
    ----------
    track, train : Track, Train
    ride : object with arrays ``t``, ``s_z``, ``v`` (and ``a``)
        The ideal ride; v and a at each station from its first passage.
    s_stations : array_like
        Front-axle stations [m].
    tangential : bool, optional
        Creep forces on (the paper's second case) or normal contact only;
        None: ``options.tangential``.
    options : RealOptions, optional
    rigid_tol : float
        Zero-eigenvalue threshold of :func:`modal_damping`.
    details : list, optional
        If given, each station's LinearizedSystem is appended to it.
    **linearize_kw
        Passed to :func:`linearize_at` (settle, loads, geometric_stiffness).

    Returns
    -------
    s : numpy.ndarray
        Stations [m].
    least_zeta : numpy.ndarray
        Least damping ratio [-] (< 0: the frozen system is unstable there).
    freq_hz : numpy.ndarray
        Damped frequency of that mode [Hz].
    """
    from ..analysis.stability import stability_map
    s = np.asarray(s_stations, float).ravel()
    v, a = _ride_at(ride, s)
    speed = dict(zip(s.tolist(), zip(v.tolist(), a.tolist())))

    def matrices(si):
        vi, ai = speed[float(si)]
        lin = linearize_at(track, train, si, vi, ai, tangential=tangential, options=options,
                           **linearize_kw)
        if details is not None:
            details.append(lin)
        return lin.M, lin.D, lin.K

    return stability_map(s, matrices, rigid_tol=rigid_tol)
