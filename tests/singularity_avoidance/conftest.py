"""Fixtures of the robot plug-in tests: the paper's 2P4R and random planar chains."""

from __future__ import annotations

from pathlib import Path

import pytest

from singularity_avoidance.cache import DeterminantCache
from singularity_avoidance.chain import PlanarChain

SPEC_2P4R = Path(__file__).resolve().parent / "data" / "robot_2p4r.yaml"

ROBOT_2P4R = {
    "joints": [
        {"name": "x", "type": "prismatic", "axis": [1, 0]},
        {"name": "y", "type": "prismatic", "axis": [0, 1]},
        {"name": "phi", "type": "revolute"},
        {"name": "q1", "type": "revolute"},
        {"name": "q2", "type": "revolute", "offset": 2.5},
        {"name": "q3", "type": "revolute", "offset": 2.0},
    ],
    "initial": {"x": 1.0, "y": 1.0, "phi": 0.0, "q1": 0.3, "q2": 1.2, "q3": -0.5},
}


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory,
                    monkeypatch: pytest.MonkeyPatch) -> None:
    """Keep the symbolic cache out of the user's home and start each test cold."""
    monkeypatch.setenv("SINGULARITY_AVOIDANCE_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    DeterminantCache.clear_memory()


@pytest.fixture
def chain_2p4r() -> PlanarChain:
    return PlanarChain.from_dict(ROBOT_2P4R)


@pytest.fixture
def spec_2p4r() -> Path:
    return SPEC_2P4R


@pytest.fixture
def robot_2p4r() -> dict[str, object]:
    return {"joints": [dict(j) for j in ROBOT_2P4R["joints"]],  # type: ignore[attr-defined]
            "initial": dict(ROBOT_2P4R["initial"])}  # type: ignore[call-overload]
