"""Benchmark: 41 x 29 schedule sweep (fill x dihedral) with 200 gains per point.

Run: ``.venv/bin/python benchmarks/bench_schedule.py [--workers N]``.  Prints the wall time.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import yawdamper as yd
from yawdamper.design.schedule import fit_schedule, sweep
from yawdamper.design.spec import load_design

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    """Time the sweep; return 0."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--workers", type=int, default=0, help="process pool size (0: serial)")
    args = ap.parse_args(argv)
    design = load_design(ROOT / "designs" / "abzug1996-baseline.toml")
    plant = yd.load_plant(design.plant)
    f0, f1 = design.envelope.fill_range
    d0, d1 = design.envelope.dihedral_range
    fills, dihedrals = np.linspace(f0, f1, 41), np.linspace(d0, d1, 29)
    gains = np.linspace(0.0, 12.0, 200)
    t0 = time.perf_counter()
    if args.workers:
        with ProcessPoolExecutor(args.workers) as ex:
            res = sweep(plant, design, fills, dihedrals, gains, executor=ex)
    else:
        res = sweep(plant, design, fills, dihedrals, gains)
    dt = time.perf_counter() - t0
    sched = fit_schedule(res)
    print(f"41 x 29 sweep, 200 gains per point ({41 * 29 * 200} closed loops), "
          f"{'serial' if not args.workers else f'{args.workers} processes'}: {dt:.2f} s "
          f"({1e3 * dt / (41 * 29):.2f} ms per point); gain range {sched.gain.min():.2f}..{sched.gain.max():.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
