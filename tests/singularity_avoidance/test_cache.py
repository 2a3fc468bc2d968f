"""Tests of the symbolic-result cache."""

from __future__ import annotations

from pathlib import Path

import pytest
import sympy as sp

from singularity_avoidance import states
from singularity_avoidance.cache import DeterminantCache, chain_key, expr_from_tree, expr_to_tree
from singularity_avoidance.chain import PlanarChain


def test_tree_round_trip() -> None:
    a, q = sp.symbols("a q", real=True)
    expr = sp.Rational(3, 2) * a * sp.sin(q) + sp.sqrt(2) * sp.cos(q + a) ** 2 - 7
    assert expr_from_tree(expr_to_tree(expr)) == expr


def test_tree_rejects_unknown_nodes() -> None:
    with pytest.raises(ValueError, match="unknown expression node"):
        expr_from_tree(["__import__", ["sym", "os"]])


def test_disk_cache_is_written_and_reused(chain_2p4r: PlanarChain, tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    cache = DeterminantCache(tmp_path)
    cold = states.classify(chain_2p4r, ["q1", "q2", "q3"], cache=cache)
    assert cache.path(chain_key(chain_2p4r)).exists()
    DeterminantCache.clear_memory()

    def forbidden(*_: object, **__: object) -> None:
        raise AssertionError("symbolic determinant recomputed despite the cache")

    monkeypatch.setattr(states, "symbolic_determinant", forbidden)
    warm = states.classify(chain_2p4r, ["q1", "q2", "q3"], cache=DeterminantCache(tmp_path))
    assert warm == cold


def test_corrupt_cache_file_is_ignored(chain_2p4r: PlanarChain, tmp_path: Path) -> None:
    cache = DeterminantCache(tmp_path)
    cache.path(chain_key(chain_2p4r)).write_text("{not json")
    rows = states.classify(chain_2p4r, ["q1", "q2", "q3"], cache=cache)
    assert len(rows) == 20


def test_key_depends_on_geometry(chain_2p4r: PlanarChain, robot_2p4r: dict) -> None:
    robot_2p4r["initial"]["q2"] = 0.5
    assert chain_key(PlanarChain.from_dict(robot_2p4r)) == chain_key(chain_2p4r)
    robot_2p4r["joints"][4]["offset"] = 3.0
    assert chain_key(PlanarChain.from_dict(robot_2p4r)) != chain_key(chain_2p4r)
