"""Long fuzz campaigns against ``hybrid validate`` / ``hybrid simulate`` (issue 15).

Draws random valid and broken spec files with the strategies of
``tests/hybrid_automata/spec_fuzz.py``, runs both commands in-process and checks their
contract (exit code 0/1/2, no traceback, a typed termination, no partial output). Unlike the
test, a campaign does not stop at the first failure: it groups failures by exception type
and place, and prints one shrunk-free example of each.

    python benchmarks/fuzz_specs.py --examples 10000 --seed 1
    python benchmarks/fuzz_specs.py --examples 500 --broken-only

The count and the findings of the latest campaign are recorded in docs/reliability.md.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
import traceback
import warnings
from pathlib import Path

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.hybrid_automata.spec_fuzz import broken_spec_text, check_cli, valid_spec_text  # noqa: E402


def _place(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    inside = [f for f in frames if "/src/" in f.filename] or frames
    last = inside[-1] if inside else None
    where = f"{Path(last.filename).name}:{last.lineno}" if last else "?"
    return f"{type(exc).__name__} at {where}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--examples", type=int, default=1000, help="specs to try (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--broken-only", action="store_true", help="only broken specs")
    parser.add_argument("--progress", type=int, default=100, metavar="N",
                        help="report progress on stderr every N specs (default 100)")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")

    findings: dict[str, tuple[int, str, str]] = {}
    codes: collections.Counter[tuple[int, int]] = collections.Counter()
    count = 0
    started = time.perf_counter()
    texts = broken_spec_text() if args.broken_only else st.one_of(valid_spec_text, broken_spec_text())

    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)

        @settings(max_examples=args.examples, deadline=None, database=None, derandomize=False,
                  phases=[Phase.generate], suppress_health_check=list(HealthCheck))
        @given(texts)
        def campaign(text: str) -> None:
            nonlocal count
            count += 1
            if count % args.progress == 0:
                print(f"... {count} specs, {len(findings)} finding(s), "
                      f"{time.perf_counter() - started:.0f} s", file=sys.stderr, flush=True)
            for p in directory.iterdir():
                p.unlink()
            try:
                codes[check_cli(text, directory)] += 1
            except Exception as exc:  # a finding: record it and go on
                key = _place(exc)
                if key not in findings:
                    print(f"... new finding: {key}", file=sys.stderr, flush=True)
                seen, example, message = findings.get(key, (0, text, str(exc)[:500]))
                findings[key] = (seen + 1, example, message)

        seed(args.seed)(campaign)()

    elapsed = time.perf_counter() - started
    print(f"{count} specs in {elapsed:.0f} s (seed {args.seed}); exit codes (validate, simulate): "
          + ", ".join(f"{k}: {v}" for k, v in sorted(codes.items())))
    print(f"{len(findings)} distinct finding(s)")
    for key, (seen, example, message) in sorted(findings.items(), key=lambda kv: -kv[1][0]):
        print(f"\n== {key}  ({seen}x)\n{message}\n-- example spec:\n{example}")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
