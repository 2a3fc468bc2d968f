"""The case-study figures (Figs. 4-10) and the animation written as files, from one real run of
the shipped spec."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.figures import write_figures

from .figure_runs import three_states_run

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PNG_NAMES = ("path", "gamma", "error", "base_joints", "arm_joints")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated once (symbolic cache kept out of the home)."""
    return three_states_run(tmp_path_factory)


@pytest.fixture(scope="module")
def written(run: RunAnalysis, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Path]]:
    out = tmp_path_factory.mktemp("figures")
    return out, write_figures(run, out, gif=True)


def test_every_file_is_written_and_returned(run: RunAnalysis, written: tuple[Path, list[Path]]) -> None:
    out, paths = written
    expected = [out / f"{run.scenario}_{name}.png" for name in PNG_NAMES]
    expected.append(out / f"{run.scenario}_animation.gif")
    assert paths == expected
    assert all(p.is_file() for p in paths)


def test_no_temporary_files_are_left(written: tuple[Path, list[Path]]) -> None:
    out, paths = written
    assert sorted(out.iterdir()) == sorted(paths)


@pytest.mark.parametrize("name", PNG_NAMES)
def test_pngs_are_valid_images(run: RunAnalysis, written: tuple[Path, list[Path]], name: str) -> None:
    path = written[0] / f"{run.scenario}_{name}.png"
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert path.stat().st_size > 10_000
    with Image.open(path) as im:
        im.verify()
    with Image.open(path) as im:
        assert im.format == "PNG"
        assert min(im.size) >= 400  # 150 dpi, a few inches
        # not a blank canvas: a figure has many distinct colours
        assert len(im.convert("RGB").getcolors(maxcolors=1 << 20) or []) > 50


def test_gif_is_an_animation(run: RunAnalysis, written: tuple[Path, list[Path]]) -> None:
    path = written[0] / f"{run.scenario}_animation.gif"
    assert path.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert path.stat().st_size <= 3_000_000
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames > 10
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
    assert not np.array_equal(first, last)  # the robot moves


def test_gif_false_skips_the_animation(run: RunAnalysis, tmp_path: Path) -> None:
    paths = write_figures(run, tmp_path / "no_gif", gif=False)
    assert [p.name for p in paths] == [f"{run.scenario}_{name}.png" for name in PNG_NAMES]
    assert sorted(p.name for p in (tmp_path / "no_gif").iterdir()) == sorted(p.name for p in paths)
