"""Run every benchmark: ``python benchmarks/run.py [--quick] [--json] [NAME...]``.

Each ``benchmarks/bench_<area>.py`` exposes ``run(quick: bool) -> list[dict]`` whose rows
have ``name, value, unit, peer, speedup`` (the peer's time / ours, measured in the same
run: above 1 is faster). Benchmarks are run on demand, never as part of the tests.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    parser.add_argument("names", nargs="*", help="only these areas (e.g. log promp)")
    args = parser.parse_args()
    sys.path[:0] = [str(HERE.parent), str(HERE.parent / "cli")]
    rows = []
    for path in sorted(HERE.glob("bench_*.py")):
        area = path.stem.removeprefix("bench_")
        if args.names and area not in args.names:
            continue
        for row in _load(path).run(args.quick):
            rows.append({"area": area, **row})
            if not args.json:
                speedup = row.get("speedup")
                ratio = f"{speedup:.1f}x" if isinstance(speedup, int | float) else "-"
                print(f"{area:<8} {row['name']:<44} {row['value']:>12.4g} {row['unit']:<10} "
                      f"peer: {row.get('peer') or '-':<28} speed-up: {ratio}", flush=True)
    if args.json:
        print(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
