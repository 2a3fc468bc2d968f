"""The animation GIF of a run: written atomically, from one real run of the shipped spec."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.figure_helpers import state_colors
from singularity_avoidance.robot_animation import write_animation

from .figure_runs import three_states_run


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated once (symbolic cache kept out of the home)."""
    return three_states_run(tmp_path_factory)


def test_failed_animation_leaves_the_old_file_and_no_temporary(run: RunAnalysis, tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "anim.gif"
    target.write_bytes(b"old")

    def broken_save(self: Image.Image, *args: object, **kwargs: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        write_animation(run, target, state_colors(run), frames=12)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["anim.gif"]
