"""A hash of every shipped spec's trajectory, to show that a change leaves runs bit-identical.

For each ``specs/*.yaml`` it simulates the spec as loaded and prints one line: a hash of the
jump times, the termination, the final state, the segments' times and states (their bytes)
and each segment's dense output at its midpoint (``repr`` of the floats), then the number of
jumps, the RHS evaluations and the cause. Compare two revisions by running it with each one's
``src`` on ``PYTHONPATH`` (``git archive REV src | tar -x -C /tmp/rev``)::

    python benchmarks/trajectory_hashes.py > new.txt
    PYTHONPATH=/tmp/rev/src python benchmarks/trajectory_hashes.py > old.txt
    diff old.txt new.txt

Run: ``python benchmarks/trajectory_hashes.py [--specs DIR]``
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

from hybrid_automata.simulate import simulate
from hybrid_automata.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent


def trajectory_line(path: Path) -> str:
    """``name hash jumps=J rhs=R cause`` of one spec's run."""
    spec = load_spec(str(path))
    tr = simulate(spec.automaton, spec.options)
    segments = [
        (
            s.location,
            repr(float(s.ts[-1])),
            hashlib.sha1(s.ts.tobytes() + s.ys.tobytes()).hexdigest(),
            list(s.ys.shape),
            None if s.dense is None else repr(s.dense(0.5 * (s.t_start + s.t_end)).tolist()),
        )
        for s in tr.segments
    ]
    record = {
        "jumps": [repr(j.t) for j in tr.jumps],
        "termination": [tr.termination.cause, repr(tr.termination.t)],
        "final": repr(tr.final_state),
        "rhs": tr.stats["rhs_evaluations"],
        "segments": segments,
    }
    digest = hashlib.sha1(json.dumps(record).encode()).hexdigest()[:12]
    return f"{path.name} {digest} jumps={len(tr.jumps)} rhs={record['rhs']} {tr.termination.cause}"


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--specs", default=str(ROOT / "specs"), help="a folder of spec files")
    args = parser.parse_args()
    for path in sorted(Path(args.specs).glob("*.yaml")):
        print(trajectory_line(path), flush=True)


if __name__ == "__main__":
    main()
