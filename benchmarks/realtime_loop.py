"""Benchmark (not a test): the 200 Hz real-time loop against the simulated PERA.

    .venv/bin/python benchmarks/realtime_loop.py [duration_s] [rate_hz] [jax|c]

Prints period, jitter and deadline-miss statistics (docs/realtime.md).  The safety layer's
watchdog is disabled here (``watchdog_misses`` above the period count) so that the whole
run is timed with the controller acting.

``c``: the period is the generated C (:class:`armctl.codegen.CompiledPeriod`, put in place
of ``SafetyLayer.compile_running``, the hook ``run_loop`` does not have yet) and the
simulated arm's plant steps are the generated C plant too (:class:`_CPlantBackend`).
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


class _CPlantBackend(SimulatedPeraBackend):
    """The simulated PERA with its plant steps in generated C (counts -> torque, RK4)."""

    lib = None

    def _compile(self, solver_name, substeps):
        lib, h = self.lib, self.Ts / substeps
        assert lib is not None

        def advance(t, q, p, counts):
            return lib.plant_step(h, substeps, lib.plant_input(counts), q, p)

        return advance


def _use_c(ctrl, rate: float):
    """The generated period and plant for the benchmark's setup; returns the backend class."""
    import numpy as np

    from armctl import codegen
    from armctl.scenario import Setup

    plant = Plant(ctrl.robot, sensors="position")
    sim = {"mode": "experiment", "rate": rate, "substeps": 4, "solver": "rk4", "t1": 1.0}
    setup = Setup(plant, ctrl, CircleReference(), np.zeros(3), np.zeros(3), sim, None, None)  # type: ignore[arg-type]
    lib = codegen.load(setup, prefix="armctl_realtime_bench")
    factory = codegen.compiled_running(lib)
    SafetyLayer.compile_running = lambda self, c, r: factory(self)  # type: ignore[method-assign]
    _CPlantBackend.lib = lib
    return _CPlantBackend


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 200.0
    period = sys.argv[3] if len(sys.argv) > 3 else "jax"
    robot = get_robot("pera3")
    ctrl = SaturatedPBC(
        robot, alpha=[11, 2, 6], beta=[400, 100, 120], Kc=[30, 20, 200], Rc=[1e-4, 1e-5, 0.45]
    )
    backend_cls = _use_c(ctrl, rate) if period == "c" else SimulatedPeraBackend
    backend = backend_cls(Plant(robot, sensors="position"), [0.0, 0.0, 0.0], rate=rate)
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
    out = {"rate": rate, "duration": duration, "period": period, **res.timing()}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
