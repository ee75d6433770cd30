"""A run folder damaged between a run and its resume, a folder that cannot be written, a kill -9, and the
scene build's bounded distance query.

A resume checks every file it continues (run.h5's rows and run identity, each ParaView frame's size)
against what the checkpoint recorded before anything in the folder changes; each refusal is one line
naming the file and what to do (exit 2 from the CLI), never a run that goes on without rows or frames.
"""

from __future__ import annotations

import numpy as np
import scipy.spatial

from conftest import base_tank
from sphwarp.api import build_scene, derive, load_config

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


# --- the scene build's fluid-boundary distance query ---------------------------------------------------------

def test_bounded_distance_query_builds_the_same_scene(monkeypatch):
    """The bounded query keeps exactly the particles of an unbounded one (fluid blocks reaching into the tank's
    walls and a beach, so particles are dropped at and near the 0.75 dp limit)."""
    cfg = load_config(base_tank(
        fluid=[{"min": [-0.03, 0.0], "max": [0.43, 0.21]}],
        boundaries=[{"type": "tank", "min": [0.0, 0.0], "max": [0.4, 0.4], "layers": 3},
                    {"type": "polygon", "points": [[0.2, 0.0], [0.4, 0.15], [0.4, 0.0]], "layers": 2}]))
    bounded = build_scene(cfg, derived=derive(cfg))
    calls = []

    class Unbounded(scipy.spatial.cKDTree):
        def query(self, x, k=1, **kw):  # the fluid-boundary query unbounded (the water column's keeps its own)
            if kw.get("distance_upper_bound") == 0.75 * cfg.dp:
                calls.append(kw.pop("distance_upper_bound"))
            return super().query(x, k=k, **kw)

    monkeypatch.setattr(scipy.spatial, "cKDTree", Unbounded)
    unbounded = build_scene(cfg, derived=derive(cfg))
    assert calls  # the build asks for a bound
    assert bounded.n_fluid == unbounded.n_fluid and bounded.n_fluid < 21 * 23  # some were dropped
    for name in ("positions", "types", "body", "density"):
        np.testing.assert_array_equal(getattr(bounded, name), getattr(unbounded, name), err_msg=name)
