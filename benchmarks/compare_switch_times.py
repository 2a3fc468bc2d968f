"""Switch times of both case studies against a ``summary.json`` of ``hybrid reproduce``.

Simulates ``specs/fig3_three_states.yaml`` and ``specs/fig2_four_states.yaml`` and prints,
per scenario, whether the switch sequence equals the reference's and the largest switch-time
difference (issue 11 asks for 1e-9 s against the times before the engine work).

Run: ``git show 7e75e1c:docs/figures/case_study/summary.json > /tmp/ref.json`` and
``python benchmarks/compare_switch_times.py /tmp/ref.json`` (default: the shipped
``docs/figures/case_study/summary.json``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = {"three_states": "specs/fig3_three_states.yaml", "four_states": "specs/fig2_four_states.yaml"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("reference", nargs="?", default=str(ROOT / "docs/figures/case_study/summary.json"))
    args = parser.parse_args()
    ref = {d["scenario"]: d for d in json.loads(Path(args.reference).read_text())}
    for name, spec_path in SCENARIOS.items():
        spec = load_spec(ROOT / spec_path)
        trajectory = simulate(spec.automaton, spec.options)
        got = [(j.t, j.target) for j in trajectory.jumps]
        want = [(s["t"], s["target"]) for s in ref[name]["switches"]]
        same = len(got) == len(want) and all(a[1] == b[1] for a, b in zip(got, want, strict=True))
        worst = max((abs(a[0] - b[0]) for a, b in zip(got, want, strict=False)), default=0.0)
        print(
            f"{name}: {trajectory.termination.cause}, sequence {'equal' if same else 'DIFFERENT'}, "
            f"max |switch-time difference| = {worst:.2e} s"
        )


if __name__ == "__main__":
    main()
