"""Particle kinds, defined once.

The state arrays are always ordered with every FLUID particle first, so that the
pressure unknowns are the first ``n_fluid`` particles.
"""
from enum import IntEnum


class Kind(IntEnum):
    FLUID = 0  #: liquid particle, carries a pressure unknown
    WALL = 1   #: static wall particle (fixed in space)
    SOLID = 2  #: particle of a free rigid body (moves with its body)


FLUID = int(Kind.FLUID)
WALL = int(Kind.WALL)
SOLID = int(Kind.SOLID)
