"""Fixtures of the robot plug-in tests: the paper's 2P4R and random planar chains."""

from __future__ import annotations

from pathlib import Path

import pytest

from singularity_avoidance.cache import DeterminantCache
from singularity_avoidance.chain import PAPER_2P4R, PlanarChain

SPEC_2P4R = Path(__file__).resolve().parent / "data" / "robot_2p4r.yaml"

ROBOT_2P4R = PAPER_2P4R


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
