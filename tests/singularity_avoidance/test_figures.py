"""The case-study figures (Figs. 4-10) and the animation, from one real run of the shipped spec."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from singularity_avoidance.analysis import RunAnalysis
from singularity_avoidance.figures import robot_outline, state_colors, write_animation, write_figures
from singularity_avoidance.reproduce import SCENARIOS, run_scenario

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PNG_NAMES = ("path", "gamma", "error", "base_joints", "arm_joints")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> RunAnalysis:
    """The three-state scenario, simulated once (symbolic cache kept out of the home)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SINGULARITY_AVOIDANCE_CACHE_DIR", str(tmp_path_factory.mktemp("fig_cache")))
        return run_scenario(SCENARIOS[0])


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


def test_state_colours_are_distinct_and_cover_every_state(run: RunAnalysis) -> None:
    colors = state_colors(run)
    assert set(colors) == set(run.states)
    assert len({tuple(c) for c in colors.values()}) == len(colors)


def test_robot_outline_matches_the_kinematics(run: RunAnalysis) -> None:
    q = run.q[0]
    out = robot_outline(run, q)
    x, y = q[run.joints.index("x")], q[run.joints.index("y")]
    np.testing.assert_allclose(out.cart.mean(axis=0), [x, y], atol=1e-12)  # cart centred on the base
    np.testing.assert_allclose(out.arm[0], [x, y], atol=1e-12)  # the arm starts at the base
    np.testing.assert_allclose(out.end_effector, run.pose[0], atol=1e-12)
    np.testing.assert_allclose(out.arm[-1], run.pose[0][:2], atol=1e-12)
    # the arm's links have the chain's link lengths (the joint offsets after the base)
    chain = run.case_study.chain
    first = run.joints.index("q1")
    links = [float(np.hypot(*chain.offsets[k])) for k in range(first + 1, len(run.joints))]
    lengths = np.hypot(*np.diff(out.arm, axis=0).T)
    np.testing.assert_allclose(lengths[: len(links)], links, rtol=1e-12)
    assert min(links) > 0
