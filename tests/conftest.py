"""Shared fixtures: the shipped 747 plant and the variants of the paper and of docs/formulation.md."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

import yawdamper as yd  # noqa: E402
from yawdamper.threads import limit_process  # noqa: E402

# one BLAS thread per test process, as the command line runs (yawdamper.threads): two xdist
# workers on two cores with two OpenBLAS threads each made small-matrix loops up to 30x slower
limit_process()
from yawdamper.units import ft  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PLANT_FILE = ROOT / "plants" / "b747-100-fc2.toml"


@pytest.fixture(scope="session")
def plant() -> yd.Plant:
    """The shipped plant: level FC2, tank attitude 3.7 deg, inboard main pair 3/4 full, dihedral 2.2 deg."""
    return yd.load_plant(PLANT_FILE)


@pytest.fixture(scope="session")
def plant_level(plant) -> yd.Plant:
    """CR-2144 FC2 as published: level flight, theta0 = alpha0 = 5.7 deg."""
    return yd.with_flight_path(plant, 0.0)


def notes_case(plant_level: yd.Plant, length_ft: float, depth_ft: float, keep: str = "l0") -> yd.Plant:
    """The independent re-computation case of docs/formulation.md section 3.

    theta0 = alpha0 = 5.7 deg, one inboard pair of the given length along the 37-deg axis
    and fuel depth at 3/4 full, zeta 0.5, eq. 14, l0 = -5 ft for the 37-ft tank.  The box
    width is made large enough for the capacity (width plays no part in the dynamics).

    ``keep="l0"`` keeps l0 = -5 ft whatever the length (the tank is extended along the same
    axis line); ``keep="x"`` keeps the fore-and-aft station of the 37-ft tank's centre while
    the centre moves outboard (l0 becomes +3 ft for the 70-ft tank).  docs/formulation.md does not say
    which was done; its 70-ft consistent-model values match ``keep="x"``.
    """
    lam = math.radians(37.0)

    def x_for(l0_ft: float, y_ft: float) -> float:
        return (l0_ft - y_ft * math.sin(lam)) / math.cos(lam) * ft  # l0 = x cos(L) + y sin(L)

    dy = length_ft * math.cos(lam)
    y_c = 10.5 + 0.5 * dy
    x_c = x_for(-5.0, y_c) if keep == "l0" else x_for(-5.0, 10.5 + 0.5 * 38.0 * math.cos(lam))
    return yd.with_tank(plant_level, "inboard_main", outboard_station=(10.5 + dy) * ft,
                        height=depth_ft / 0.75 * ft, width=100.0, x_centroid=x_c)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="session", autouse=True)
def _campaign_store(tmp_path_factory):
    """design-report's [clearance] campaigns go to a store of this session (never the user's cache)."""
    import os

    old = os.environ.get("YAWDAMPER_CAMPAIGN_STORE")
    os.environ["YAWDAMPER_CAMPAIGN_STORE"] = str(tmp_path_factory.mktemp("campaign-store"))
    yield
    if old is None:
        os.environ.pop("YAWDAMPER_CAMPAIGN_STORE", None)
    else:
        os.environ["YAWDAMPER_CAMPAIGN_STORE"] = old


@pytest.fixture(scope="session")
def dask_client():
    """A two-worker Dask ``LocalCluster`` (one thread each, dashboard on a free port) and its client."""
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0",
                                       processes=True, silence_logs=40)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    """One quick design-report run shared by the report tests (HTML, PDF, JSON, browser, PDF layout).

    Two designs: the shipped baseline under a hostile name (every criterion, the LMI maps at
    quick depth) and a destabilizing variant
    with a few cheap criteria (no LMI work).
    """
    from yawdamper.report.cli import main

    from .test_report_support import FEW, NASTY, PLANT, design_file

    tmp = tmp_path_factory.mktemp("report")
    d1 = design_file(tmp, "nasty", name=NASTY, description="notes with *markup* & <b>tags</b> @ref")
    d2 = design_file(tmp, "negative", name="negative gain", gain=-3.98,
                     expected='expected_failures = ["closed_loop_stable", "dutch_roll_zeta"]', criteria=FEW)
    out = tmp / "out"
    rc = main([str(PLANT), str(d1), str(d2), "-o", str(out), "--quick", "--no-progress"])
    return rc, out, (NASTY, "negative gain")


@pytest.fixture(scope="session")
def shipped_run(tmp_path_factory):
    """The gate run CI makes on the shipped designs, writing the report too (computed once).

    Quick envelope grid and certificate depth (conclusive for the shipped designs), 2 spawned workers,
    ``--check-expected`` with JUnit output.  Returns ``(exit code, outdir, junit path)``.
    """
    import contextlib
    import io

    from yawdamper.report.cli import main

    from .test_report_support import PLANT, ROOT

    tmp = tmp_path_factory.mktemp("shipped")
    designs = sorted(str(p) for p in (ROOT / "designs").glob("*.toml"))
    junit = tmp / "shipped.xml"
    out = tmp / "report"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main([str(PLANT), *designs, "--check-expected", "--quick", "--jobs", "2",
                   "--junit", str(junit), "-o", str(out), "--no-progress"])
    return rc, out, junit, buf.getvalue()


#: Session results (and module caches) that are expensive: the tests that use one run on one
#: xdist worker (``--dist loadgroup``, pyproject's addopts), so each is computed once.
_GROUPS = (("shipped_run", "shipped_run"), ("quick_run", "quick_run"))
#: Heavy end-to-end fixtures (a whole design-report run each): the tests that use one are slow
#: (``-m "not slow"`` skips them; CI runs them).
_SLOW_FIXTURES = {"shipped_run", "quick_run"}
_MODULE_GROUPS = {"test_schedule": "schedule"}  # its evaluations are cached per process


def pytest_collection_modifyitems(config, items):
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        if names & _SLOW_FIXTURES:
            item.add_marker(pytest.mark.slow)
        group = next((g for fx, g in _GROUPS if fx in names), None)
        if group is None:
            group = _MODULE_GROUPS.get(item.module.__name__.rsplit(".", 1)[-1])
        if group is not None:
            item.add_marker(pytest.mark.xdist_group(group))

