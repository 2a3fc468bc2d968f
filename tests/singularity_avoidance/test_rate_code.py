"""The generated joint-rate functions against the loop-based path they unroll.

Random planar chains (offsets scalar or 2-vector, arbitrary prismatic axes, end-effector
offsets), random secondary sets, times before, inside and after the task's moves (quintic
and cubic, two on one coordinate) and plans that are running, finished, not started or of
zero duration: the generated rates are the reference path's floats, exactly.
"""

from __future__ import annotations

import copy
from itertools import combinations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from singularity_avoidance.avoidance import AvoidanceDynamics, CaseStudy
from singularity_avoidance.chain import PAPER_2P4R, PlanarChain, paper_2p4r
from singularity_avoidance.config import AvoidanceSpec
from singularity_avoidance.davies import SingularSecondaryError
from singularity_avoidance.fast_kinematics import FastChain
from singularity_avoidance.kinematics import end_effector_pose
from singularity_avoidance.rate_code import joint_rate_function, joint_rate_source
from singularity_avoidance.states import KinematicState
from singularity_avoidance.task import EndEffectorTask, TaskSpec

from .sa_strategies import chains_and_postures

_MOVES = [
    {"coordinate": "xe", "displacement": 0.7, "start": 0.0, "end": 3.0},
    {"coordinate": "phie", "displacement": -0.4, "start": 1.0, "end": 4.0, "profile": "cubic"},
    {"coordinate": "xe", "displacement": -0.2, "start": 2.0, "end": 2.5},
]


def _case_study(chain: PlanarChain, secondary: tuple[str, ...], moves: list[dict[str, object]]) -> CaseStudy:
    state = KinematicState.build(chain, "s", secondary)
    task = EndEffectorTask.from_spec(
        TaskSpec.model_validate({"duration": 4.0, "moves": moves}),
        [float(v) for v in end_effector_pose(chain, chain.initial_posture)],
    )
    return CaseStudy("random", chain, {"s": state}, {"s": "initial"}, {}, task,
                     AvoidanceSpec(locations=["s"], clik_gain=0.7), chain.initial)


_plan = st.tuples(
    st.floats(-1.0, 3.0),  # t0
    st.floats(-2.0, 2.0),  # p0
    st.floats(-1.0, 1.0),  # v0
    st.floats(-1.0, 1.0),  # a0
    st.floats(-2.0, 2.0),  # pf
    st.one_of(st.just(0.0), st.floats(0.05, 5.0)),  # T (0: no maneuver)
)


@settings(deadline=None)
@given(chains_and_postures(), st.floats(-1.0, 5.0), st.data())
def test_generated_rates_are_the_reference_floats(
    case: tuple[PlanarChain, np.ndarray], t: float, data: st.DataObject
) -> None:
    chain, q = case
    secondary = data.draw(st.sampled_from(list(combinations(chain.names, 3))))
    try:
        cs = _case_study(chain, secondary, _MOVES)
    except SingularSecondaryError:
        assume(False)
    dyn = AvoidanceDynamics(cs)
    plans = [v for _ in range(chain.n) for v in data.draw(_plan)]
    y = np.concatenate([q, plans])
    try:
        expected = dyn.reference_joint_rates("s", t, y).tolist()
    except SingularSecondaryError:
        with pytest.raises(SingularSecondaryError):
            dyn.joint_rates("s", t, y)
        return
    assert dyn.rate_list("s", t, y) == expected
    assert dyn.joint_rates("s", t, y).tolist() == expected
    assert dyn.flow("s")(t, y).tolist() == expected + [0.0] * (6 * chain.n)


def test_singular_secondary_matrix_gives_none_and_the_named_error() -> None:
    chain = paper_2p4r()
    cs = _case_study(chain, ("q1", "q2", "q3"), _MOVES[:1])
    dyn = AvoidanceDynamics(cs)
    task = cs.task
    fn = joint_rate_function(FastChain(chain), [0, 1, 2], [3, 4, 5], task.hot_moves, task.xi0, 0.7, dyn.rtol)
    q = chain.posture({"q2": 0.0})
    y = np.concatenate([q, np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], chain.n)])
    assert fn(0.5, y.tolist()) is None
    with pytest.raises(SingularSecondaryError, match=r"state 's'.*q2=0"):
        dyn.flow("s")(0.5, y)


def test_the_code_depends_on_the_geometry_not_on_the_task_numbers() -> None:
    """A campaign over the task's amplitudes or the gain reuses one source; another link
    length is another source (the geometry is written into the code)."""
    chain = FastChain(paper_2p4r())
    moves = [(0, True), (2, False)]
    source = joint_rate_source(chain, [0, 1, 2], [3, 4, 5], moves)
    assert source == joint_rate_source(FastChain(paper_2p4r()), [0, 1, 2], [3, 4, 5], moves)
    longer = copy.deepcopy(PAPER_2P4R)
    longer["joints"][-1]["offset"] = 2.6
    assert joint_rate_source(FastChain(PlanarChain.from_dict(longer)), [0, 1, 2], [3, 4, 5], moves) != source
    # chains compare by geometry: the remembered sources are keyed by it
    assert FastChain(paper_2p4r()) == chain and hash(FastChain(paper_2p4r())) == hash(chain)
    assert FastChain(PlanarChain.from_dict(longer)) != chain
    y = np.concatenate([paper_2p4r().initial_posture, np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 6)]).tolist()
    hot = [(0, 0.0, 10.0, 2.0, True)]
    slow = joint_rate_function(chain, [0, 1, 2], [3, 4, 5], hot, (1.0, 1.0, 0.5), 1.0, 1e-12)(5.0, y)
    fast = joint_rate_function(chain, [0, 1, 2], [3, 4, 5], [(0, 0.0, 10.0, 4.0, True)], (1.0, 1.0, 0.5),
                               1.0, 1e-12)(5.0, y)
    assert slow is not None and fast is not None and slow != fast


def test_a_state_needs_three_secondary_joints() -> None:
    with pytest.raises(ValueError, match="3 secondary joints"):
        joint_rate_function(FastChain(paper_2p4r()), [0, 1, 2], [3, 4], [], (0.0, 0.0, 0.0), 1.0, 1e-12)
