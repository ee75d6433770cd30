"""Particle codes: one per particle, in the scene (`Scene.types`) and on the device (`State.code`).

The scene holds FLUID, FIXED and MOVING; EXCLUDED is set on the device for a fluid particle taken out of the
run (see `sphwarp.integrators.symplectic`). Kernels compare against the plain ints `CODE_*`.
"""

from enum import IntEnum


class ParticleCode(IntEnum):
    FLUID = 0
    FIXED = 1  # fixed boundary (DBC)
    MOVING = 2  # boundary with a prescribed motion
    EXCLUDED = 3  # fluid particle taken out of the run


CODE_FLUID = int(ParticleCode.FLUID)
CODE_FIXED = int(ParticleCode.FIXED)
CODE_MOVING = int(ParticleCode.MOVING)
CODE_EXCLUDED = int(ParticleCode.EXCLUDED)
