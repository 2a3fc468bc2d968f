"""Tests of the planar chain description and its validation."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid_automata.errors import HybridAutomatonError
from singularity_avoidance.chain import InvalidChainError, PlanarChain, UnknownJointError


def test_2p4r_geometry_and_parameters(chain_2p4r: PlanarChain) -> None:
    assert chain_2p4r.names == ("x", "y", "phi", "q1", "q2", "q3")
    assert chain_2p4r.parameters == {"a1": 2.5, "a2": 2.0}
    assert chain_2p4r.is_revolute.tolist() == [False, False, True, True, True, True]
    np.testing.assert_array_equal(chain_2p4r.axes[:2], [[1, 0], [0, 1]])
    np.testing.assert_array_equal(chain_2p4r.initial_posture, [1, 1, 0, 0.3, 1.2, -0.5])


def test_posture_overrides_initial(chain_2p4r: PlanarChain) -> None:
    q = chain_2p4r.posture({"q2": 0.78})
    assert q[chain_2p4r.index("q2")] == 0.78
    assert q[chain_2p4r.index("x")] == 1.0
    assert chain_2p4r.as_mapping(q)["q2"] == 0.78


def test_unknown_joint_names_the_joints(chain_2p4r: PlanarChain) -> None:
    with pytest.raises(UnknownJointError, match="unknown joint 'q9'; joints: phi, q1"):
        chain_2p4r.index("q9")


def test_vector_offsets_and_explicit_symbols(robot_2p4r: dict) -> None:
    robot_2p4r["joints"][4] = {"name": "q2", "type": "revolute", "offset": 2.5, "symbol": "L1"}
    robot_2p4r["joints"][5] = {"name": "q3", "type": "revolute", "offset": [2.0, -0.5]}
    robot_2p4r["end_effector"] = {"offset": 0.3}
    chain = PlanarChain.from_dict(robot_2p4r)
    assert chain.parameters == {"L1": 2.5, "d1_x": 2.0, "d1_y": -0.5, "a2": 0.3}


def test_prismatic_axis_is_normalized(robot_2p4r: dict) -> None:
    robot_2p4r["joints"][0]["axis"] = [3, 4]
    chain = PlanarChain.from_dict(robot_2p4r)
    np.testing.assert_allclose(chain.axes[0], [0.6, 0.8])


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda r: r["joints"][0].pop("axis"), "joint 'x': a prismatic joint needs an axis"),
        (lambda r: r["joints"][2].update(axis=[1, 0]), "joint 'phi': a revolute joint takes no axis"),
        (lambda r: r["joints"][0].update(axis=[0, 0]), "joint 'x': axis must be finite and nonzero"),
        (lambda r: r["joints"][3].update(name="phi"), "joint 'phi': duplicate joint name"),
        (lambda r: r["joints"][3].update(name="x_e"), "joint 'x_e': name is reserved"),
        (lambda r: r["joints"][3].update(name="1q"), "joint '1q': name must be an identifier"),
        (lambda r: r["joints"][4].update(symbol="q3"), "symbol 'q3' is also a joint name"),
        (lambda r: r["initial"].pop("q3"), "joint 'q3': missing initial value"),
        (lambda r: r["initial"].update(z=1.0), "unknown joint 'z'"),
    ],
)
def test_invalid_chains_name_the_joint(robot_2p4r: dict, change, message: str) -> None:
    change(robot_2p4r)
    with pytest.raises(InvalidChainError, match=message) as info:
        PlanarChain.from_dict(robot_2p4r)
    assert isinstance(info.value, HybridAutomatonError)
