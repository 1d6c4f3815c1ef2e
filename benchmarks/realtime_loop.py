"""Benchmark (not a test): the 200 Hz real-time loop against the simulated PERA.

    .venv/bin/python benchmarks/realtime_loop.py [duration_s] [rate_hz]

Prints period, jitter and deadline-miss statistics (docs/realtime.md).  The safety layer's
watchdog is disabled here (``watchdog_misses`` above the period count) so that the whole
run is timed with the controller acting.
"""

import json
import sys
import time

import armctl  # noqa: F401
from armctl.control import SaturatedPBC
from armctl.hardware import SafetyLayer, SimulatedPeraBackend, joint_map, run_loop
from armctl.references import CircleReference
from armctl.robots import get_robot
from armctl.sim import Plant


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 200.0
    robot = get_robot("pera3")
    ctrl = SaturatedPBC(
        robot, alpha=[11, 2, 6], beta=[400, 100, 120], Kc=[30, 20, 200], Rc=[1e-4, 1e-5, 0.45]
    )
    backend = SimulatedPeraBackend(Plant(robot, sensors="position"), [0.0, 0.0, 0.0], rate=rate)
    K = int(duration * rate)
    safety = SafetyLayer(
        backend.chain,
        joint_map(robot, backend.chain),
        rate=rate,
        robot=robot,
        watchdog_misses=K + 1,
    )
    t = time.perf_counter()
    run_loop(backend, ctrl, CircleReference(), duration=0.05, rate=rate, safety=safety)  # compile
    print(f"compile + warm-up: {time.perf_counter() - t:.1f} s", file=sys.stderr)
    safety.watchdog_misses = K + 1
    res = run_loop(
        backend, ctrl, CircleReference(), duration=duration, rate=rate, realtime=True, safety=safety
    )
    print(json.dumps({"rate": rate, "duration": duration, **res.timing()}, indent=1))


if __name__ == "__main__":
    main()
