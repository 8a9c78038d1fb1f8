"""What the checks of one run of the thesis diff share: derivations made once per run, not per process.

Several checks need the same derived values (the PUMA's Ke and Kl, the planar arm's τ, the
data files' texts).  :func:`per_run` makes each once inside :func:`one_run`, which
:func:`derive.thesis.check.run` and :func:`derive.thesis.outputs.products` open; the memo is
dropped when the run ends, so nothing persists between runs or reaches other callers, and
outside a run every call derives afresh.
"""

from __future__ import annotations

import functools
from contextlib import contextmanager
from contextvars import ContextVar

# The memo of the run in progress (None outside one): derivations the checks share, such as the
# PUMA's Ke, are made once per run and dropped with it; nothing persists between runs.
_RUN_MEMO: ContextVar[dict | None] = ContextVar("thesis_run_memo", default=None)


@contextmanager
def one_run():
    """Inside the block, every :func:`per_run` derivation is made once (a block inside another shares its memo)."""
    token = _RUN_MEMO.set({} if _RUN_MEMO.get() is None else _RUN_MEMO.get())
    try:
        yield
    finally:
        _RUN_MEMO.reset(token)


def per_run(derivation):
    """A derivation the checks share: made once inside :func:`one_run`, afresh outside it.

    Its arguments must be hashable; its result must not be mutated by a caller.
    """
    @functools.wraps(derivation)
    def shared(*args):
        memo = _RUN_MEMO.get()
        if memo is None:
            return derivation(*args)
        key = (derivation, args)
        if key not in memo:
            memo[key] = derivation(*args)
        return memo[key]
    return shared
