"""The 2^k corner grid of a spec's ``verify:`` ranges, each corner checked by ``hybrid verify``.

For every corner of the ``[low, high]`` ranges under ``verify.vary.plugin`` (k ranges, 2^k
corners) it writes a copy of SPEC (in ``--out``, default a temporary directory) with the
corner's values set at their dotted paths and no ``vary`` (so the single example *is* the
corner), runs ``hybrid verify`` on it (:func:`hybrid_automata.cli.main`, ``--examples 1``) and
prints one line per corner and property. Exit code 0 when every property holds at every
corner, 1 otherwise.

Run: ``python benchmarks/corner_campaign.py specs/fig3_robust.yaml [--out DIR] [--set PATH=VALUE]...``
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import itertools
import json
import tempfile
from pathlib import Path
from typing import Any

import yaml

from hybrid_automata.cli import main as hybrid_main


def set_path(data: Any, path: str, value: Any) -> None:
    """Set ``data[a][b][0]...`` for the dotted ``path`` ``a.b.0...`` (list indices as digits)."""
    *parents, last = path.split(".")
    node = data
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("spec")
    parser.add_argument("--out", type=Path, default=None, help="directory of the corner specs")
    parser.add_argument(
        "--set", dest="sets", action="append", default=[], metavar="PATH=VALUE",
        help="set a dotted path of the spec (value read as YAML) in every corner, e.g. "
        "avoidance.switching.entry_margin=null",
    )
    args = parser.parse_args()
    source = Path(args.spec)
    data = yaml.safe_load(source.read_text(encoding="utf-8"))
    varied = data["verify"]["vary"]["plugin"].items()
    ranges = {k: v for k, v in varied if isinstance(v, list) and len(v) == 2}
    out = args.out or Path(tempfile.mkdtemp(prefix="corners-"))
    out.mkdir(parents=True, exist_ok=True)
    print(f"corner grid of {source}: 2^{len(ranges)} = {2 ** len(ranges)} corners")
    failed = 0
    for n, corner in enumerate(itertools.product(*ranges.values())):
        spec = copy.deepcopy(data)
        del spec["verify"]["vary"]
        for path, value in zip(ranges, corner, strict=True):
            set_path(spec, path, float(value))
        for item in args.sets:
            path, _, text = item.partition("=")
            set_path(spec, path, yaml.safe_load(text))
        target = out / f"{source.stem}_corner{n:02d}.yaml"
        target.write_text(yaml.safe_dump(spec, sort_keys=False, allow_unicode=True), encoding="utf-8")
        report = out / f"{source.stem}_corner{n:02d}.json"
        with contextlib.redirect_stdout(io.StringIO()):
            code = hybrid_main(
                ["verify", str(target), "--examples", "1", "--jobs", "1", "--json", str(report)]
            )
        result = json.loads(report.read_text(encoding="utf-8"))
        values = ", ".join(f"{p}={v:g}" for p, v in zip(ranges, corner, strict=True))
        refuted = [p["name"] for p in result["properties"] if not p["holds"]]
        failed += code != 0
        verdict = "holds" if code == 0 else "REFUTED " + "; ".join(refuted)
        print(f"  corner {n:2d} ({values}): {verdict}")
    print(f"{2 ** len(ranges) - failed} of {2 ** len(ranges)} corners: every property holds")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
