"""Benchmark (not a test): thesis 000 Appendix D's tuning loop, vectorised.

    .venv/bin/python benchmarks/appendix_d_grid.py [repeats]

Evaluates all 70 x 70 x 51 = 249 900 (R_c, K_c, beta) points of the script's loop
(alpha = (11, 2, 6), line 56) with ``jax.vmap``: the 9 x 9 Jacobian of lines 39-47 by
autodiff and its eigenvalues, batched.  Prints the first call (trace + compile + run),
the steady-state run time, and the best three gain sets as the script prints them
(lines 124-133).  ``docs/performance.md`` quotes the numbers.
"""

import json
import os
import sys
import time

import numpy as np

import armctl  # noqa: F401
from armctl.tuning import appendix_d as ad


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    pts = ad.grid_points()
    t = time.perf_counter()
    res = ad.search(points=pts)
    first = time.perf_counter() - t
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        res = ad.search(points=pts)
        runs.append(time.perf_counter() - t)
    print(f"grid: {res.size} points, {int(res.accepted.sum())} accepted "
          f"(max Re <= 0 and min Re > {ad.LOWER_LIMIT:g}, 2 significant digits)")  # fmt: skip
    print(f"first call (trace + compile + run): {first:.2f} s")
    print(f"steady state: best {min(runs):.2f} s, median {float(np.median(runs)):.2f} s "
          f"over {repeats} runs ({res.size / min(runs):,.0f} points/s)")  # fmt: skip
    names = ("best", "second best", "third best")
    for name, b in zip(names, res.best):
        lam = np.round(b["eigenvalues"].real, 2)
        print(f"The {name} solution was: i = {b['Rc']:6.4f}, j = {b['Kc']:6.3f}, "
              f"k = {b['beta']:6.1f}; max Re = {b['max_real']:.4f}; Re(eig) = {lam.tolist()}")  # fmt: skip
    print(
        json.dumps(
            {
                "points": res.size,
                "first_call_s": first,
                "steady_best_s": min(runs),
                "cpu_count": os.cpu_count(),
                "best": [{k: b[k] for k in ("Rc", "Kc", "beta", "max_real")} for b in res.best],
            }
        )
    )


if __name__ == "__main__":
    main()
