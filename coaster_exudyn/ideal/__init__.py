"""The ideal (one-DOF) train: kinematics at fixed s_z, ride dynamics s_z(t), g-loads.

Zamora Agusti and Kecskemethy, "Self-excitability of roller coaster trains
along spatial trajectories", sec. 2.1.
"""
from .kinematics import BodyStates, KinematicsSolution, solve_kinematics
from .dynamics import IdealRide, simulate_ride
from .gloads import SeatLoads, rigid_train_gloads, seat_gloads

__all__ = ["KinematicsSolution", "BodyStates", "solve_kinematics", "IdealRide",
           "simulate_ride", "rigid_train_gloads", "seat_gloads", "SeatLoads"]
