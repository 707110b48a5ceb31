"""Suspension kinematics: the one-batch pose solve against the continuation, side by side.

Usage::

    python benchmarks/bench_poses.py [--sizes 1 8 24 50 100 200] [--seconds 0.5]

For the linkage suspension types (double wishbone, five-link, MacPherson) and each
population size N (hardpoints perturbed by 3 mm about the type's reference), it times
``analyze_kinematics`` (coefficients, the 17-point bump curves and both wheels' roll
travel) with the poses solved by :func:`components.suspension_linkage.solve_poses` (every
travel point in one Newton batch from the first-order prediction, issue 16) and by
:func:`components.suspension_linkage.continued_poses` (the continuation, the earlier
implementation and the batch's fallback), in the same process, one after the other, and
prints CPU milliseconds per call, their ratio and the largest difference of any output.
No timed assertion.
"""

from __future__ import annotations

import argparse
import time
from contextlib import contextmanager

import numpy as np

import components.suspension_kinematics as kinematics
import components.suspension_linkage as linkage
from components.suspension_kinematics import DEFAULT_TRAVEL_MM, analyze_kinematics
from plugins.suspensions.double_wishbone import DoubleWishbone
from plugins.suspensions.five_link import FiveLink
from plugins.suspensions.macpherson import MacPherson


@contextmanager
def continuation():
    """Solve every pose by the continuation (the implementation before the batch)."""
    kinematics.solve_poses = linkage.continued_poses
    try:
        yield
    finally:
        kinematics.solve_poses = linkage.solve_poses


def per_call_ms(fn, seconds: float) -> tuple[float, dict]:
    """Return the CPU milliseconds per call of ``fn`` over about ``seconds`` and its output."""
    out = fn()
    t0, k = time.process_time(), 0
    while time.process_time() - t0 < seconds:
        fn()
        k += 1
    return 1e3 * (time.process_time() - t0) / max(k, 1), out


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 8, 24, 50, 100, 200])
    parser.add_argument("--seconds", type=float, default=0.5,
                        help="CPU seconds per measurement")
    args = parser.parse_args()
    travel = DEFAULT_TRAVEL_MM * 1e-3
    print("| suspension | N | batch (ms) | continuation (ms) | ratio | max abs. diff. |")
    print("|---|---|---|---|---|---|")
    for susp in (DoubleWishbone(), FiveLink(), MacPherson()):
        ref = susp.reference_hardpoints()
        for n in args.sizes:
            P = ref[None] + np.random.default_rng(n).normal(0.0, 0.003, (n, *ref.shape))

            def run(P=P, susp=susp):
                return analyze_kinematics(susp, P, travel).values

            fast_ms, fast = per_call_ms(run, args.seconds)
            with continuation():
                slow_ms, slow = per_call_ms(run, args.seconds)
            diff = max(float(np.max(np.abs(fast[k] - slow[k]))) for k in fast)
            print(f"| {susp.id} | {n} | {fast_ms:.2f} | {slow_ms:.2f} | "
                  f"{slow_ms / fast_ms:.2f} | {diff:.1e} |", flush=True)


if __name__ == "__main__":
    main()
