"""The ``simulate`` sub-command: the paper's nonlinear transient cases.

``register(subparsers)`` adds the sub-command; ``run(args) -> int`` runs it.
"""

from __future__ import annotations

import argparse
import math
import sys

from .io import load_plant
from .loop import YawDamper
from .nonlinear.cases import CASES, PAPER_DAMPER, case_summary, run_case
from .nonlinear.model import NonlinearOptions
from .units import ft


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``simulate`` sub-command to an argparse ``subparsers`` object.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        From ``parser.add_subparsers()``.

    Returns
    -------
    argparse.ArgumentParser
        The sub-command parser (its handler is set as ``func=run``).
    """
    p = subparsers.add_parser("simulate", help="nonlinear transient of one of the paper's cases",
                              description="Trim the plant and simulate a 5-deg right rudder pulse "
                              "(Abzug 1996 Figs. 7-9) with the nonlinear 6-DOF + slosh model.")
    p.add_argument("plant", help="plant TOML file")
    p.add_argument("--case", choices=CASES, default="rudder_pulse")
    p.add_argument("--t-end", type=float, default=None, help="final time [s] (default 60, 300 long_record)")
    p.add_argument("--dt", type=float, default=0.02, help="RK4 step [s]")
    p.add_argument("--gain", type=float, default=PAPER_DAMPER.gain, help="yaw damper gain, CR-2144 [s]")
    p.add_argument("--washout", type=float, default=PAPER_DAMPER.washout, help="washout [1/s]")
    p.add_argument("--no-damper", action="store_true", help="yaw damper off")
    p.add_argument("--stops", choices=("linear", "ends", "none"), default="linear")
    p.add_argument("--csv", default=None, help="write the time histories to this CSV file")
    p.add_argument("--plot", default=None, help="write a figure (PNG/PDF) to this file")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Run the ``simulate`` sub-command; print a summary.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`register`'s parser.

    Returns
    -------
    int
        0 on success.
    """
    plant = load_plant(args.plant)
    damper = None if args.no_damper else YawDamper(args.gain, args.washout)
    res = run_case(args.case, plant, damper, t_end=args.t_end, dt=args.dt,
                   options=NonlinearOptions(stops=args.stops))
    s = case_summary(res)
    out = sys.stdout
    tr = res.trim
    out.write(f"case: {res.name}: {res.description}\n")
    out.write(f"trim: alpha {math.degrees(tr.alpha):.3f} deg, theta {math.degrees(tr.theta):.3f} deg, "
              f"elevator {math.degrees(tr.elevator):.3f} deg, thrust {tr.thrust / 1e3:.1f} kN\n")
    for name, e in tr.fuel.items():
        out.write(f"  fuel {name}: e_trim {e / ft:+.3f} ft{' (on stop)' if tr.on_stop[name] else ''}\n")
    t_end = float(res.response.time[-1])
    out.write(f"t_end {t_end:g} s: beta peak {math.degrees(s['beta_peak']):.2f} deg, final "
              f"{math.degrees(s['beta_final']):+.3f} deg; bank final {math.degrees(s['phi_final']):+.2f} deg\n")
    for el in res.model.elements:
        out.write(f"  {el.name}: peak |e - e_trim| {s['peak_' + el.name] / ft:.3f} ft, "
                  f"mean (2nd half) {s['mean_' + el.name] / ft:+.3f} ft\n")
    out.write(f"  fuel bias (mean of masses, 2nd half) {s['e_bias'] / ft:+.3f} ft (+ = right)\n")
    if args.csv:
        _csv(res, args.csv)
        out.write(f"wrote {args.csv}\n")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .plots.transients import plot_case

        plot_case(res)
        plt.gcf().savefig(args.plot, dpi=120)
        plt.close("all")
        out.write(f"wrote {args.plot}\n")
    return 0


def _csv(res, path: str) -> None:
    import numpy as np

    r = res.response
    data = np.vstack([np.asarray(r.time)[None], np.asarray(r.outputs)]).T
    np.savetxt(path, data, delimiter=",", header=",".join(["time"] + list(r.output_labels)), comments="")
