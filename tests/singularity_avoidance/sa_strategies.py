"""Hypothesis strategies of the robot plug-in tests: random planar chains and postures."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from singularity_avoidance.chain import PlanarChain

__all__ = ["chains_and_postures", "planar_chains"]

_length = st.floats(-3.0, 3.0, allow_nan=False).map(lambda v: round(v, 3))
_angle = st.floats(-np.pi, np.pi, allow_nan=False)


@st.composite
def planar_chains(draw: st.DrawFn, min_joints: int = 3, max_joints: int = 6) -> PlanarChain:
    """Random planar serial chains (offsets scalar or 2-vector, arbitrary prismatic axes)."""
    n = draw(st.integers(min_joints, max_joints))
    joints = []
    for i in range(n):
        kind = draw(st.sampled_from(["prismatic", "revolute"]))
        offset = draw(st.one_of(_length, st.tuples(_length, _length)))
        joint: dict[str, object] = {"name": f"j{i}", "type": kind, "offset": offset}
        if kind == "prismatic":
            theta = draw(_angle)
            joint["axis"] = [round(float(np.cos(theta)), 3), round(float(np.sin(theta)), 3)]
            if joint["axis"] == [0.0, 0.0]:
                joint["axis"] = [1.0, 0.0]
        joints.append(joint)
    initial = {f"j{i}": draw(st.floats(-2.0, 2.0, allow_nan=False)) for i in range(n)}
    ee = draw(st.one_of(_length, st.tuples(_length, _length)))
    return PlanarChain.from_dict({"joints": joints, "initial": initial,
                                  "end_effector": {"offset": ee}})


@st.composite
def chains_and_postures(draw: st.DrawFn, max_joints: int = 6
                        ) -> tuple[PlanarChain, np.ndarray]:
    chain = draw(planar_chains(max_joints=max_joints))
    q = np.array([draw(st.floats(-3.0, 3.0, allow_nan=False)) for _ in range(chain.n)])
    return chain, q
