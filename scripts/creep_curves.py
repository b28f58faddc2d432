"""Creep force curves of a train file's running wheel (Polach's method).

Usage: ``python scripts/creep_curves.py --out out/creep [--train models/default.toml]
[--wheel-type running] [--load 2500]``.
Writes ``creep_curves.png``: the force on the wheel against the
longitudinal creepage (left) and against the lateral creepage with and
without spin (right). Every contact value comes from the train file: the
wheel type's radius and Polach parameters, the ``[materials]`` tread and
rail constants and the ``[rail]`` radius; the load defaults to the train's
mean static running-wheel load. Kalker's linear law is dashed; named
reference sets of :data:`coaster_exudyn.contact.polach.REFERENCE_SETS`
(``--compare``) are drawn dotted for comparison.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from coaster_exudyn import G0
from coaster_exudyn.contact.hertz import combined_elastic_constants, hertz_semi_axes
from coaster_exudyn.contact.kalker import kalker_coefficients
from coaster_exudyn.contact.polach import REFERENCE_SETS, polach_forces
from coaster_exudyn.errors import InputError
from coaster_exudyn.train import Train

DEFAULT_TRAIN = Path(__file__).resolve().parents[1] / "models" / "default.toml"
#: Rolling speed [m/s] at which mu(w) is evaluated.
DEFAULT_SPEED = 10.0


def mean_static_load(train: Train) -> float:
    """Train weight shared equally by its running wheels [N] (level track)."""
    n_running = sum(1 for _, _, kind, _ in train.wheel_labels if kind == "running")
    return train.total_mass * G0 / n_running


def wheel_contact(train: Train, load: float, wheel_type: str = "running"):
    """(a, b, G, c11, c22, c23) of ``wheel_type`` of ``train`` on its rail at ``load`` [N]."""
    mat = train.materials
    E_star, G, nu = combined_elastic_constants(mat.tread_youngs_modulus, mat.tread_poisson_ratio,
                                               mat.rail_youngs_modulus, mat.rail_poisson_ratio)
    a, b = hertz_semi_axes(load, train.wheel_types[wheel_type].radius, train.rail.rail_radius,
                           E_star)
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    return a, b, G, c11, c22, c23


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/creep"), help="output directory")
    parser.add_argument("--train", type=Path, default=DEFAULT_TRAIN,
                        help="train model file (default: models/default.toml)")
    parser.add_argument("--wheel-type", default="running", choices=("running", "side", "upstop"),
                        help="wheel type of the train file")
    parser.add_argument("--load", type=float, default=None,
                        help="wheel load Q [N] (default: the train's mean static running-wheel load)")
    parser.add_argument("--speed", type=float, default=DEFAULT_SPEED, help="rolling speed V [m/s]")
    parser.add_argument("--spin", type=float, nargs="+", default=[0.5, 2.0],
                        help="nonzero spin creepages psi [1/m] for the lateral plot")
    parser.add_argument("--compare", nargs="*", default=["pu_on_steel_basic", "steel_dry"],
                        choices=sorted(REFERENCE_SETS),
                        help="Polach reference sets drawn for comparison")
    args = parser.parse_args(argv)
    train = Train.from_file(args.train)
    wtype = train.wheel_types[args.wheel_type]
    Q = mean_static_load(train) if args.load is None else args.load
    if not Q > 0.0:
        raise InputError(f"must be > 0 N, got {Q!r}", where="--load")
    V = args.speed
    args.out.mkdir(parents=True, exist_ok=True)

    a, b, G, c11, c22, c23 = geom = wheel_contact(train, Q, args.wheel_type)
    s = np.linspace(-0.15, 0.15, 601)
    zero = np.zeros_like(s)
    own = wtype.polach

    fig = Figure(figsize=(11, 4.5))
    FigureCanvasAgg(fig)
    ax_x, ax_y = fig.subplots(1, 2)

    curves = [(own, f"{train.name}.toml {args.wheel_type} (mu0 = {own.mu0:g})", "-")]
    curves += [(REFERENCE_SETS[n], f"{n} (mu0 = {REFERENCE_SETS[n].mu0:g})", ":")
               for n in args.compare]
    for params, label, style in curves:
        Fx, _ = polach_forces(Q, s, zero, zero, V, *geom, *params.kernel_args())
        ax_x.plot(s, -Fx / 1e3, style, label=label)
    ax_x.plot(s, G * a * b * c11 * s / 1e3, "k--", lw=0.8, label="Kalker linear")

    psis = [0.0] + list(args.spin) + [-p for p in args.spin]
    for psi in psis:
        _, Fy = polach_forces(Q, zero, s, psi, V, *geom, *own.kernel_args())
        ax_y.plot(s, -Fy / 1e3, label=f"psi = {psi:g} 1/m")
    ax_y.plot(s, G * a * b * c22 * s / 1e3, "k--", lw=0.8, label="Kalker linear, psi = 0")

    mu_max = max(p.mu0 for p, _, _ in curves)
    for ax, name in ((ax_x, "longitudinal creepage s_x [-]"), (ax_y, "lateral creepage s_y [-]")):
        ax.set_xlabel(name)
        ax.set_ylim(-1.3 * Q * mu_max / 1e3, 1.3 * Q * mu_max / 1e3)
        ax.axhline(Q * own.mu0 / 1e3, color="0.6", lw=0.6)
        ax.axhline(-Q * own.mu0 / 1e3, color="0.6", lw=0.6)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    ax_x.set_ylabel("creep force against the slip, -F_x [kN]")
    ax_y.set_ylabel("creep force against the slip, -F_y [kN]")
    fig.suptitle(f"{args.train.name}: {args.wheel_type} wheel R_w = {wtype.radius:g} m on tube "
                 f"R_R = {train.rail.rail_radius:g} m, Q = {Q:.0f} N, V = {V:g} m/s: "
                 f"a = {a * 1e3:.1f} mm, b = {b * 1e3:.1f} mm, G = {G / 1e6:.1f} MPa",
                 fontsize=9)
    fig.tight_layout()
    path = args.out / "creep_curves.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
