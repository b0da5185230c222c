"""Benchmark of the robust stability margin (issue 20): our bracket against the published one.

For every peer example of :mod:`yawdamper.robust.peers`, in one process: our bracket
(:func:`yawdamper.robust.robstab`, lower = proof, upper = witness), the published bracket (or
the exact margin where it is known in closed form), the ratio of the two widths (ours /
published; ``exact`` examples show our width relative to the exact value), the critical
frequency, the wall and CPU times, and the baseline: a dense eigenvalue grid of the declared box (21
points per parameter, capped at 20,000 points), evidence about its points only, with the ratio
robstab time / grid time (none for the examples with a dynamic ``ULTIDyn`` element, which a grid of
real values cannot sample).  With ``--designs`` the shipped scheduled design's rows follow in the
same columns (no published bracket exists for them: ``none``).

Run: ``.venv/bin/python benchmarks/bench_robust.py [--ferreres] [--designs]`` (``--ferreres`` adds
the 14-parameter transport aircraft of MathWorks' "Real Mu Analysis", which prints no margin;
``--designs`` the shipped scheduled design's declared derivative box, slosh damping and gain
scatter on a 5 x 4 fill x dihedral grid, :func:`yawdamper.robust.design_lft.envelope_margin`, then
the proof over the whole envelope of ``robust_margin`` with and without the low band of
:mod:`yawdamper.robust.lowband`, and a global search for the worst point, evidence only).
"""

from __future__ import annotations

import argparse
import itertools
import math
import time

import numpy as np

from yawdamper.robust import peers
from yawdamper.robust.dgsolve import FTOL
from yawdamper.robust.robstab import lft_data, robstab


def grid_time(model) -> tuple[float, float]:  # noqa: ANN001 (a USS or UMat)
    """Seconds of a dense eigenvalue grid of the declared box, and its largest real part."""
    sysd, params = lft_data(model)
    p = len(sysd.names)
    n = max(2, min(21, int(20000 ** (1.0 / p))))
    axes = [np.linspace(params[nm].delta_range[0], params[nm].delta_range[1], n) for nm in sysd.names]
    t0 = time.perf_counter()
    worst = -math.inf
    for d in itertools.product(*axes):
        worst = max(worst, float(np.linalg.eigvals(sysd.state_matrix(np.array(d))).real.max()))
    return time.perf_counter() - t0, worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ferreres", action="store_true", help="add the 14-parameter transport aircraft")
    ap.add_argument("--designs", action="store_true", help="add the scheduled design's declared box")
    ap.add_argument("--k1", action="store_true", help="only the declared box (k = 1): the volume proved in 120 s")
    args = ap.parse_args()
    if args.k1:
        declared_box_volume(*_scheduled())
        return
    cases = [f() for f in peers.PEERS]
    if args.ferreres:
        cases.append(peers.ferreres_transport())
    print(f"{'example':46s} {'ours [lower, upper]':>22s} {'published / exact':>22s} {'width ratio':>11s} "
          f"{'w_c':>9s} {'wall':>7s} {'cpu':>7s} {'grid':>7s} {'ratio':>6s}")
    for c in cases:
        t0, c0 = time.perf_counter(), time.process_time()
        m = robstab(c.model, time_limit=120.0)
        t, cpu = time.perf_counter() - t0, time.process_time() - c0
        dynamic = bool(m.dynamic)
        tg = grid_time(c.model)[0] if not dynamic else math.nan  # a real grid cannot sample an LTI Delta
        if c.published is not None:
            pub = f"[{c.published[0]:.5g}, {c.published[1]:.5g}]"
            pw = c.published[1] - c.published[0]
            rs = f"{(m.upper - m.lower) / pw:.3g}" if pw > 0 else "pub. 0"
        elif c.exact is not None:
            pub = f"exact {c.exact:.5g}"
            rs = f"{(m.upper - m.lower) / c.exact:.2e}*"
        else:
            pub, rs = "none printed", "-"
        grid = f"{tg:6.2f}s {t / tg:6.1f}" if not dynamic else f"{'-':>7s} {'-':>6s}"
        _row(c.name, m.lower, m.upper, pub, rs, m.critical_frequency, t, cpu, grid)
    print("* exact examples: our bracket width divided by the exact margin (relative width).")
    print("pub. 0: the source prints lower = upper (the old robuststab, bounds on a frequency grid).")
    print("Dynamic (ultidyn) examples have no grid baseline: a grid of real values cannot sample an LTI Delta.")
    if args.designs:
        from yawdamper.robust.design_lft import envelope_margin

        plant, design = _scheduled()
        for names in (["N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v"],
                      ["N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v", "slosh_damping", "gain_factor"]):
            t0, c0 = time.perf_counter(), time.process_time()
            em = envelope_margin(plant, design, names, grid=(5, 4), time_limit=120.0)
            t, cpu = time.perf_counter() - t0, time.process_time() - c0
            worst = min(em.points, key=lambda p: p[2].upper if math.isfinite(em.upper) else p[2].lower)[2]
            _row(f"scheduled, {len(names)} params, {len(em.points)} env. points", em.lower, em.upper, "none", "-",
                 worst.critical_frequency, t, cpu, "")
            print(f"    {em.summary()}")
        whole_envelope(plant, design)
        declared_box_volume(plant, design)


def whole_envelope(plant, design) -> None:  # noqa: ANN001 (Plant, Design)
    """The proof over the whole envelope (robust_margin's) as shipped and against its baselines, and a global search.

    The baselines in the same process are the same proof without the pencil-pair LFT
    (``envelope_mu.DESCRIPTOR`` off), with the sweep's D-G minimizations to SciPy's default
    tolerance (``realmu.SWEEP_FTOL``), without the element coordinates
    (``family.ELEMENT_COORDINATES`` off: the box's own coordinates with the products), with the plain mean value form
    (``sequential=False``), with :mod:`yawdamper.robust.lowband` switched off as well
    (``low_band=False``: the whole-axis sweep alone), and, the other way, the shipped proof on
    two worker processes (started and warmed before the clock).  The global search (scipy's
    differential evolution over the fill x dihedral envelope x the declared box at ``k = 1`` and
    ``1.1``) is evidence about the points it visits only: how close the exact margin is to 1.
    Then the aperiodic margin (:func:`~yawdamper.robust.envelope_margin.envelope_aperiodic_margin`,
    ``det(-A) > 0`` proved), in one process and on the two workers.
    """
    from scipy.optimize import differential_evolution

    from yawdamper.parallel import executor_from
    from yawdamper.robust import envelope_margin
    from yawdamper.robust.box import ParameterBox
    from yawdamper.robust.design_lft import PROOF_PARAMETERS
    from yawdamper.robust.family import ClosedLoopFamily
    from yawdamper.robust.margin import declared_ranges, scaled_ranges

    names = [p.name for p in design.uncertainty if p.name in PROOF_PARAMETERS]
    lows = {}
    quarter: dict[str, float] = {}  # seconds to prove k = 1/4, where proved
    ex = executor_from(None, 2)
    assert ex is not None
    list(ex.map(_warm, range(4)))
    from yawdamper.robust import envelope_mu as envelope_module
    from yawdamper.robust import family as family_module
    from yawdamper.robust import realmu as realmu_module

    shipped_ftol = realmu_module.SWEEP_FTOL
    variants = (("shipped", True, True, None), ("state-matrix LFT", True, True, None),
                ("default L-BFGS-B tolerance", True, True, None), ("factor coordinates", True, True, None),
                ("plain mean value form", True, False, None),
                ("plain form, whole-axis only", False, False, None), ("shipped, 2 workers", True, True, ex))
    try:
        for label, low_band, sequential, executor in variants:
            # the baseline without the element coordinates (the box's own, with the products), in this process
            family_module.ELEMENT_COORDINATES = label != "factor coordinates"
            # the pencil-pair LFT off (the state matrix's enclosure and cell_lft), in this process
            envelope_module.DESCRIPTOR = label != "state-matrix LFT"
            # the sweep's minimizations to SciPy's default tolerance (the split rule keeps its own)
            realmu_module.SWEEP_FTOL = FTOL if label == "default L-BFGS-B tolerance" else shipped_ftol
            t0, c0 = time.perf_counter(), time.process_time()
            pm = envelope_margin.envelope_robust_margin(plant, design, names, time_limit=120.0, low_band=low_band,
                                                    sequential=sequential, executor=executor)
            t, cpu = time.perf_counter() - t0, time.process_time() - c0
            family_module.ELEMENT_COORDINATES = True
            envelope_module.DESCRIPTOR = True
            realmu_module.SWEEP_FTOL = shipped_ftol
            lows[label] = pm.lower
            for tr in pm.trials:
                if tr.k == 0.25 and tr.status == "certified":
                    quarter[label] = tr.elapsed
            _row(f"scheduled, {len(names)} params, whole env. ({label})", pm.lower, pm.upper, "none", "-",
                 pm.critical_frequency if pm.eigenvalue is not None else None, t, cpu, "")
            print("    " + "; ".join(f"k={tr.k:g} {tr.status} ({tr.cells} cells, {tr.elapsed:.1f} s)"
                                     for tr in pm.trials))
        # no aperiodic divergence (robust.aperiodic): det(-A) > 0, a necessary condition of stability
        for label, executor in (("serial", None), ("2 workers", ex)):
            t0, c0 = time.perf_counter(), time.process_time()
            am = envelope_margin.envelope_aperiodic_margin(plant, design, names, time_limit=120.0, executor=executor)
            t, cpu = time.perf_counter() - t0, time.process_time() - c0
            _row(f"scheduled, det(-A) > 0, whole env. ({label})", am.lower, am.upper, "none", "-", None, t, cpu, "")
            print("    " + "; ".join(f"k={tr.k:g} {tr.status} ({tr.cells} cells, {tr.elapsed:.1f} s)"
                                     for tr in am.trials))
    finally:
        ex.shutdown(cancel_futures=True)
    for label in lows:
        base = lows["plain form, whole-axis only"]
        ratio = f"ratio {lows[label] / base:.3g}" if base > 0 else "baseline 0"
        print(f"    proved k ({label}): {lows[label]:.4g} ({ratio} to the plain whole-axis baseline)")
    ref = quarter.get("plain mean value form")
    for label, t in quarter.items():
        speed = f", {ref / t:.2f}x the plain form's speed" if ref else ""
        print(f"    k = 1/4 proved in {t:.1f} s ({label}){speed}")
    env = design.envelope
    fam = ClosedLoopFamily(plant, design, tanks=tuple(env.tanks), formulation=design.formulation)
    for k in (1.0, 1.1):
        scaled, _ = scaled_ranges(declared_ranges(design, names), k)
        box = ParameterBox.fill_dihedral(env.fill_range, env.dihedral_range).with_parameters(scaled)

        def neg_alpha(x, box=box):  # noqa: ANN001, ANN202
            A, _ = fam.point(box.names, tuple(x))
            return -float(np.linalg.eigvals(A).real.max())

        t0 = time.perf_counter()
        r = differential_evolution(neg_alpha, list(zip(box.lower, box.upper, strict=True)), maxiter=60, popsize=20,
                                   seed=1, tol=1e-10)
        at = ", ".join(f"{n} {v:.4g}" for n, v in zip(box.names, r.x, strict=True))
        dt = time.perf_counter() - t0
        print(f"    global search at k = {k:g} (evidence): largest Re {-r.fun:+.3g} 1/s in {dt:.0f} s at {at}")


def _scheduled():  # noqa: ANN202 (Plant, Design)
    """The shipped plant and scheduled design."""
    from pathlib import Path

    import yawdamper as yd
    from yawdamper.design.schema import load_design

    root = Path(__file__).resolve().parents[1]
    return yd.load_plant(root / "plants/b747-100-fc2.toml"), load_design(root / "designs/scheduled.toml")


def declared_box_volume(plant, design) -> None:  # noqa: ANN001 (Plant, Design)
    """The declared box itself (``k = 1``) over the whole envelope: the share of its volume proved in 120 s.

    One process, as shipped and against three baselines in the same process: without the
    pencil-pair LFT (``envelope_mu.DESCRIPTOR`` off), with the sweep's D-G minimizations to
    SciPy's default tolerance (``realmu.SWEEP_FTOL``) and without the sweep with the fuel's own
    frequency near an empty tank (``envelope_mu.FUEL_FREQUENCY`` off).  The share is the product of each cell's
    relative widths, summed over the certified cells.
    """
    from yawdamper.robust import envelope_mu as envelope_module
    from yawdamper.robust import realmu as realmu_module
    from yawdamper.robust.box import ParameterBox
    from yawdamper.robust.design_lft import PROOF_PARAMETERS
    from yawdamper.robust.family import ClosedLoopFamily
    from yawdamper.robust.margin import declared_ranges, scaled_ranges

    names = [p.name for p in design.uncertainty if p.name in PROOF_PARAMETERS]
    env = design.envelope
    fam = ClosedLoopFamily(plant, design, tanks=tuple(env.tanks), formulation=design.formulation)
    scaled, _ = scaled_ranges(declared_ranges(design, names), 1.0)
    box = ParameterBox.fill_dihedral(env.fill_range, env.dihedral_range).with_parameters(scaled)
    shipped_ftol = realmu_module.SWEEP_FTOL
    shares = {}
    for label in ("shipped", "state-matrix LFT", "default L-BFGS-B tolerance", "no fuel-frequency sweep"):
        envelope_module.DESCRIPTOR = label != "state-matrix LFT"
        envelope_module.FUEL_FREQUENCY = label != "no fuel-frequency sweep"
        realmu_module.SWEEP_FTOL = FTOL if label == "default L-BFGS-B tolerance" else shipped_ftol
        try:
            t0 = time.perf_counter()
            pr = envelope_module.prove_envelope(fam, box, time_limit=120.0)
            t = time.perf_counter() - t0
        finally:
            envelope_module.DESCRIPTOR = True
            envelope_module.FUEL_FREQUENCY = True
            realmu_module.SWEEP_FTOL = shipped_ftol
        share = sum(ParameterBox(box.names, c.lower, c.upper).volume_fraction(box)
                    for c in pr.cells if c.status == "certified")
        shares[label] = share
        print(f"    declared box (k = 1), whole envelope, one process ({label}): {100 * share:.1f} % of the volume "
              f"proved in {t:.0f} s, {len(pr.cells)} cells, {pr.status}")
    for base_label in ("state-matrix LFT", "no fuel-frequency sweep"):
        base = shares[base_label]
        if base > 0:
            print(f"    ratio of the proved shares, shipped to {base_label}: {shares['shipped'] / base:.2f}")


def _warm(i: int) -> int:
    """Import the proof's modules in a worker (so that the clock does not time the imports)."""
    import yawdamper.robust.envelope_mu  # noqa: F401

    return i


def _row(name: str, lower: float, upper: float, pub: str, ratio: str, wc: float | None, t: float, cpu: float,
         extra: str) -> None:
    """One line of the table: wall and CPU seconds (the CPU time of all threads hardly grows with the
    load of a shared machine; the wall time does)."""
    ours = f"[{lower:.5g}, {upper:.5g}]"
    w = "-" if wc is None else f"{wc:.4g}"
    print(f"{name:46s} {ours:>22s} {pub:>22s} {ratio:>11s} {w:>9s} {t:6.1f}s {cpu:6.1f}s {extra}")


if __name__ == "__main__":
    main()
