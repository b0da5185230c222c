"""The ``yawdamper`` command: mode tables, slosh parameters, paper studies, nonlinear simulations,
clearance campaigns and the robust stability margin of a model file.

``main(argv) -> int`` parses arguments, checks every argument and output path, loads the
files, calls the library and prints.  Exit status 0 on success, 2 on bad input (the message
names file, key and value, or the option), 128 + N when stopped by signal N; never a
traceback.  Tables print SI values with the unit in every column header.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from .errors import InputError, YawdamperError
from .io import load_plant
from .lateral import airframe_model, lateral_model
from .limits import LIMITS, Limit
from .loop import YawDamper, closed_loop
from .modes import mode_table
from .nonlinear.cases import CASES, PAPER_DAMPER, case_summary, run_case
from .nonlinear.model import NonlinearOptions
from .outputs import Interrupted, check_output_file, check_single_values, stop_on_signals, write_atomically
from .plant import Plant
from .progress import Progress
from .slosh import slosh_elements
from .units import deg, ft, signal_unit

__all__ = ["main", "console", "build_parser"]

#: Limits of the command-line numbers (checked before any computation).
DT_LIMIT = Limit(1e-4, 0.1, "s")          # RK4 step: stable and accurate for the 747 (README)
T_END_LIMIT = Limit(0.1, 3600.0, "s")
MAX_STEPS = 200_000                        # t_end / dt: about 10 s of CPU
PAPER_DEPTH_FT = Limit(0.01, 30.0, "ft")   # fuel depths of the `paper` study, in ft as the paper
PAPER_LENGTH_FT = Limit(1.0, 300.0, "ft")
MAX_PAPER_CASES = 1000
#: Washout of ``modes --gain`` [1/s] (the paper's).
MODES_WASHOUT = 0.368
#: Seconds after which a step that is still running prints a line on stderr.
HEARTBEAT = 5.0


def _check(value: float, lim: Limit, option: str) -> float:
    if not lim.contains(value):
        raise InputError(f"must be within {lim.describe()}", key=option, value=value)
    return value


def _plant(path: str) -> Plant:
    return load_plant(path)


# ------------------------------------------------------------------------------------------- modes
def _damper(args: argparse.Namespace, plant: Plant) -> YawDamper:
    if args.design:
        from .design.schema import check_envelope_tanks, check_plant_matches, load_design

        if args.washout is not None:
            raise InputError("--washout applies to --gain only: the design file sets its own washout",
                             key="--washout", value=args.washout)

        design = load_design(args.design)
        check_plant_matches(design, args.plant)
        check_envelope_tanks(design, plant)
        # a scheduled design: the gain at the plant's own fill and dihedral
        tank = plant.tank(design.envelope.tanks[0])
        return design.damper_at(tank.fill, tank.dihedral)
    washout = MODES_WASHOUT if args.washout is None else args.washout
    _check(args.gain, LIMITS["YawDamper"]["gain"], "--gain")
    _check(washout, LIMITS["YawDamper"]["washout"], "--washout")
    return YawDamper(gain=args.gain, washout=washout)


def _cmd_modes(args: argparse.Namespace, progress: Progress) -> int:
    plant = _plant(args.plant)
    damper = _damper(args, plant)
    progress.step("mode tables", show=False)
    out = sys.stdout
    models = [("airframe only", airframe_model(plant))]
    models += [(f"slosh, {f}", lateral_model(plant, f, merge_pairs=not args.no_merge))
               for f in ("consistent", "abzug1996")]
    out.write(f"plant: {plant.name}\n")
    out.write(f"yaw damper: delta_r = {damper.gain:+.3f} s * s/(s + {damper.washout:g} 1/s) * r "
              f"(CR-2144 rudder convention)\n")
    for line in damper.describe().splitlines():
        out.write(f"  {line}\n")
    for label, sys_ in models:
        for loop, s in (("open loop", sys_), ("closed loop", closed_loop(sys_, damper))):
            out.write(f"\n== {label}, {loop} ({s.nstates} states) ==\n")
            out.write(mode_table(s).format() + "\n")
    return 0


# ------------------------------------------------------------------------------------------- slosh
def _cmd_slosh(args: argparse.Namespace, progress: Progress) -> int:
    plant = _plant(args.plant)
    els = slosh_elements(plant, merge_pairs=False, include_fixed=True)
    print(f"plant: {plant.name}; theta0 = {math.degrees(plant.flight.theta0):.2f} deg")
    head = (f"{'element':<22} {'length [m]':>10} {'depth [m]':>9} {'omega [rad/s]':>13} {'mf/m [-]':>8} "
            f"{'w2e/g [-]':>9} {'e_ss [m]':>9} {'travel [m]':>10} {'fixed':>5}")
    print(head)
    print("-" * len(head))
    for e in els:
        print(f"{e.name:<22} {e.length:10.3f} {e.depth:9.3f} {e.omega:13.3f} "
              f"{e.mass / plant.mass.mass:8.3f} {e.steady_shift_ratio:+9.4f} {e.e_steady:+9.3f} "
              f"{e.travel:10.3f} {'yes' if e.fixed else 'no':>5}")
    print("mf/m: sloshing mass over airplane mass; w2e/g: steady shift omega^2 e_ss / g "
          "(Abzug 1996 eq. 16); travel: linear range of the fuel centroid")
    empty = [t.name for t in plant.tanks if t.fill == 0]
    if empty:
        print(f"empty tanks (no slosh): {', '.join(empty)}")
    return 0


# ------------------------------------------------------------------------------------------- paper
def _cmd_paper(args: argparse.Namespace, progress: Progress) -> int:
    from .studies import real_root_study

    for option, values, lim in (("--depths", args.depths, PAPER_DEPTH_FT), ("--lengths", args.lengths,
                                                                             PAPER_LENGTH_FT)):
        for v in values:
            _check(v, lim, option)
    if len(args.depths) * len(args.lengths) > MAX_PAPER_CASES:
        raise InputError(f"at most {MAX_PAPER_CASES} depth x length cases", key="--depths/--lengths",
                         value=len(args.depths) * len(args.lengths))
    plant = _plant(args.plant)
    progress.step("real-root study", show=False)
    st = real_root_study(plant, depths=tuple(d * ft for d in args.depths),
                         lengths=tuple(a * ft for a in args.lengths))
    print(f"depths {', '.join(f'{d:g}' for d in args.depths)} ft; lengths "
          f"{', '.join(f'{a:g}' for a in args.lengths)} ft (the paper's units; the table is in SI)")
    print(st.format())
    return 0


# ---------------------------------------------------------------------------------------- simulate
def _check_plot_format(path: Path) -> None:
    from .plots.output import supported_formats

    ext = path.suffix.lower().lstrip(".")
    fmts = supported_formats()
    if ext not in fmts:
        raise InputError(f"unknown figure format; use one of {sorted(fmts)}", key="--plot", value=str(path))


def _cmd_simulate(args: argparse.Namespace, progress: Progress) -> int:
    # every argument and output path first: nothing is computed for a run that cannot finish
    dt = _check(args.dt, DT_LIMIT, "--dt")
    t_end = args.t_end if args.t_end is not None else (300.0 if args.case == "long_record" else 60.0)
    _check(t_end, T_END_LIMIT, "--t-end")
    if t_end / dt > MAX_STEPS:
        raise InputError(f"--t-end / --dt = {t_end / dt:.0f} steps; at most {MAX_STEPS}", key="--t-end",
                         value=t_end)
    if not args.no_damper:
        _check(args.gain, LIMITS["YawDamper"]["gain"], "--gain")
        _check(args.washout, LIMITS["YawDamper"]["washout"], "--washout")
    csv = check_output_file(args.csv, "--csv") if args.csv else None
    plot = check_output_file(args.plot, "--plot") if args.plot else None
    if plot is not None:
        _check_plot_format(plot)
    plant = _plant(args.plant)
    damper = None if args.no_damper else YawDamper(args.gain, args.washout)
    progress.step(f"simulate {args.case}", show=False)
    res = run_case(args.case, plant, damper, t_end=t_end, dt=dt, options=NonlinearOptions(stops=args.stops))
    s = case_summary(res)
    out = sys.stdout
    tr = res.trim
    out.write(f"case: {res.name}: {res.description}\n")
    out.write(f"trim: alpha {math.degrees(tr.alpha):.3f} deg, theta {math.degrees(tr.theta):.3f} deg, "
              f"elevator {math.degrees(tr.elevator):.3f} deg, thrust {tr.thrust / 1e3:.1f} kN\n")
    for name, e in tr.fuel.items():
        out.write(f"  fuel {name}: e_trim {e:+.4f} m{' (on stop)' if tr.on_stop[name] else ''}\n")
    t_last = float(res.response.time[-1])
    out.write(f"t_end {t_last:g} s: beta peak {s['beta_peak_rad'] / deg:.2f} deg, final "
              f"{s['beta_final_rad'] / deg:+.3f} deg; bank final {s['phi_final_rad'] / deg:+.2f} deg\n")
    for el in res.model.elements:
        out.write(f"  {el.name}: peak |e - e_trim| {s[f'peak_{el.name}_m']:.4f} m, "
                  f"mean (2nd half) {s[f'mean_{el.name}_m']:+.4f} m\n")
    out.write(f"  fuel bias (mean of masses, 2nd half) {s['e_bias_m']:+.4f} m (+ = right)\n")
    if csv is not None:
        progress.step(f"write {csv}", show=False)
        write_atomically(csv, lambda tmp: _write_csv(res, tmp))
        out.write(f"wrote {csv}\n")
    if plot is not None:
        from .plots.output import save_figure
        from .plots.transients import plot_case

        progress.step(f"write {plot}", show=False)
        plot_case(res)
        write_atomically(plot, lambda tmp: save_figure(tmp, fmt=plot.suffix.lstrip(".").lower()))
        out.write(f"wrote {plot}\n")
    return 0


def _write_csv(res, path: Path) -> None:
    import numpy as np

    r = res.response
    labels = ["time", *r.output_labels]
    header = ",".join(f"{n} [{signal_unit(n)}]" for n in labels)  # SI, the unit in every column
    data = np.vstack([np.asarray(r.time)[None], np.asarray(r.outputs)]).T
    np.savetxt(path, data, delimiter=",", header=header, comments="")


# ------------------------------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``yawdamper`` command."""
    p = argparse.ArgumentParser(
        prog="yawdamper",
        description="Yaw damper workbench for airplanes with fuel sloshing in swept wing tanks: mode "
                    "tables, slosh parameters, the paper's real-root study and nonlinear simulations.",
        epilog="Exit status: 0 success, 2 bad input (the message names the file, key and value), "
               "128+N stopped by signal N.")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    m = sub.add_parser("modes", help="mode tables: airframe only, consistent and abzug1996, open and closed loop",
                       description="Mode tables of the airframe-only, consistent and abzug1996 models, open and "
                                   "closed loop.")
    m.add_argument("plant", help="plant file (TOML)")
    g = m.add_mutually_exclusive_group()
    g.add_argument("--design", help="design file (TOML) for the closed loop (its 'plant' key must name PLANT)")
    g.add_argument("--gain", type=float, default=3.98,
                   help="yaw damper gain, CR-2144 convention [s] (default: the paper's 3.98)")
    m.add_argument("--washout", type=float, default=None,
                   help=f"washout frequency [1/s] with --gain (default {MODES_WASHOUT:g})")
    m.add_argument("--no-merge", action="store_true", help="keep left and right tanks separate")
    m.set_defaults(func=_cmd_modes)
    s = sub.add_parser("slosh", help="slosh parameters of every tank at the trim attitude",
                       description="Slosh parameters of every tank at the trim attitude (SI).")
    s.add_argument("plant", help="plant file (TOML)")
    s.set_defaults(func=_cmd_slosh)
    pa = sub.add_parser("paper", help="published vs consistent real roots over tank depth and length",
                        description="Published (eq. 13) versus consistent largest real roots over fuel depth "
                                    "and tank length; inputs in ft as the paper quotes them, the table in SI.")
    pa.add_argument("plant", help="plant file (TOML)")
    pa.add_argument("--depths", type=float, nargs="+", default=[1.0, 1.5, 2.0],
                    help=f"fuel depths [ft] (default 1 1.5 2; {PAPER_DEPTH_FT.describe()})")
    pa.add_argument("--lengths", type=float, nargs="+", default=[37.0, 50.0, 70.0],
                    help=f"tank lengths along the axis [ft] (default 37 50 70; {PAPER_LENGTH_FT.describe()})")
    pa.set_defaults(func=_cmd_paper)
    si = sub.add_parser("simulate", help="nonlinear transient of one of the paper's cases",
                        description="Trim the plant and simulate a 5-deg right rudder pulse (Abzug 1996 "
                                    "Figs. 7-9) with the nonlinear 6-DOF + slosh model.")
    si.add_argument("plant", help="plant file (TOML)")
    si.add_argument("--case", choices=CASES, default="rudder_pulse")
    si.add_argument("--t-end", type=float, default=None,
                    help=f"final time [s] (default 60, 300 for long_record; {T_END_LIMIT.describe()})")
    si.add_argument("--dt", type=float, default=0.02, help=f"RK4 step [s] (default 0.02; {DT_LIMIT.describe()})")
    si.add_argument("--gain", type=float, default=PAPER_DAMPER.gain, help="yaw damper gain, CR-2144 [s]")
    si.add_argument("--washout", type=float, default=PAPER_DAMPER.washout, help="washout [1/s]")
    si.add_argument("--no-damper", action="store_true", help="yaw damper off")
    si.add_argument("--stops", choices=("linear", "ends", "none"), default="linear",
                    help="fuel travel stops (default linear: the linear range)")
    si.add_argument("--csv", default=None, help="write the time histories to this CSV file (SI, unit in the header)")
    si.add_argument("--plot", default=None, help="write a figure to this file (png, pdf, svg, ...)")
    si.set_defaults(func=_cmd_simulate)
    from . import _cli_campaign  # the campaign sub-command (issue 15)

    _cli_campaign.register(sub)
    from . import _cli_robstab  # robstab of a model file of your own (issue 20)

    _cli_robstab.register(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``yawdamper`` command; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help, --version (0) or a usage error (2)
        return e.code if isinstance(e.code, int) else 2
    progress = Progress(None, heartbeat=HEARTBEAT)
    try:
        check_single_values(parser, args)
        with stop_on_signals():
            return int(args.func(args, progress) or 0)
    except YawdamperError as e:  # InputError, TrimError, ...: the message names what is wrong
        print(f"yawdamper: error: {e}", file=sys.stderr)
        return 2
    except Interrupted as e:
        print(f"yawdamper: {e.reason}; no output file was left half written", file=sys.stderr)
        return e.exit_code
    except BrokenPipeError:  # stdout closed by the reader (| head): stop quietly, as shell tools do
        _silence_stdout()
        return 128 + 13
    except OSError as e:  # an output that became unwritable after the checks (disk full, ...)
        print(f"yawdamper: error: {e.filename or ''}: {e.strerror or e}", file=sys.stderr)
        return 2
    except Exception as e:  # an internal error: a short summary, never a traceback
        tb = traceback.extract_tb(e.__traceback__)[-3:]
        where = "; ".join(f"{Path(f.filename).name}:{f.lineno} in {f.name}" for f in tb)
        print(f"yawdamper: internal error: {type(e).__name__}: {e}\n  at {where}", file=sys.stderr)
        return 2
    finally:
        progress.close()



def _silence_stdout() -> None:
    """Point stdout at /dev/null so that the interpreter's final flush raises no second error."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def console() -> None:
    """The console script: :func:`main`, ended by :func:`yawdamper.outputs.exit_command`."""
    from .outputs import exit_command
    from .threads import limit_process

    limit_process()  # small matrices throughout: one BLAS thread (yawdamper.threads)
    exit_command(main())


if __name__ == "__main__":  # pragma: no cover
    console()
