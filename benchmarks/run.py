"""Run every busctrl benchmark: ``python benchmarks/run.py [--json] [NAME ...]``.

Each ``benchmarks/bench_<name>.py`` defines ``NAME`` and ``run() -> dict`` returning
``{"ratio": alternative time / busctrl time, "baseline": "what was compared",
"max_rel_diff": largest relative difference of the results}``, both timed in the same
run. Benchmarks are run on demand, never as part of the test suite.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def discover() -> dict[str, object]:
    """Benchmark modules by name, in file-name order."""
    found = {}
    for path in sorted(HERE.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        found[module.NAME] = module
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    parser.add_argument("--json", action="store_true", help="print a JSON object keyed by benchmark name")
    args = parser.parse_args(argv)
    benchmarks = discover()
    unknown = sorted(set(args.names) - set(benchmarks))
    if unknown:
        parser.error(f"unknown benchmark(s) {unknown}; available: {sorted(benchmarks)}")
    results = {}
    for name, module in benchmarks.items():
        if args.names and name not in args.names:
            continue
        results[name] = module.run()
        if not args.json:
            r = results[name]
            print(f"{name:<22} ratio {r['ratio']:8.1f}  max_rel_diff {r['max_rel_diff']:.2e}  vs {r['baseline']}")
    if args.json:
        json.dump(results, sys.stdout, indent=2)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
