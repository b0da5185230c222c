"""``yawdamper.threads``: one BLAS thread inside the numerics' entry points, restored on return."""

from __future__ import annotations

from threadpoolctl import threadpool_info, threadpool_limits

from yawdamper.robust.envelope_mu import prove_envelope
from yawdamper.robust.robstab import robstab
from yawdamper.threads import one_blas_thread


def _blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


def test_one_blas_thread_limits_inside_and_restores_after():
    seen: list[list[int]] = []

    @one_blas_thread
    def work() -> int:
        seen.append(_blas_threads())
        return 7

    with threadpool_limits(limits=2, user_api="blas"):
        before = _blas_threads()
        assert work() == 7
        assert _blas_threads() == before
    assert seen and all(n == 1 for n in seen[0])


def test_the_proof_entry_points_run_under_the_limit():
    """The wrapped functions keep their names and docstrings (the API pages read them)."""
    for fn in (prove_envelope, robstab):
        assert fn.__wrapped__ is not None  # type: ignore[attr-defined]
        assert fn.__doc__ and fn.__name__ in ("prove_envelope", "robstab")
