"""The experiment figures of merit of Table 5.1 (thesis 000 section 5.3.4), from a loop run.

Per model joint ``q_i`` over the window ``start < t <= stop`` (Table 5.1: one circle,
5 < t <= 20):

* ``max_counts``: the largest |command| in counts on the joint's motor(s);
* ``energy``: the "total energy used" per motor by (5.18): the written counts turned back
  into motor current by the amplifier polynomials (3.13) (the linear map (5.36) for the
  wrist), |I| [A] integrated by the trapezoidal rule over the window, times the motor's
  nominal voltage [V] -- joules (the thesis labels them N m).  For a joint driven by two
  motors (q1: S1, S2; q3: E1, E2) it is the mean of the two; the thesis notes the joint
  total is twice as large.  (5.18)'s limits are printed reversed (from 20 to 5).
* ``max_error`` / ``mean_error``: max and mean of |q_i - q_d,i| of the *measured* angles.

The joint -> motor assignment is read from the chain (the motors whose torque map has a
non-zero entry for the joint), not typed.
"""

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError

#: Table 5.1's window, s: one circle after the 5 s initialisation.
TABLE_5_1_WINDOW = (5.0, 20.0)
#: The transient after the window opens that :func:`table_5_1`'s ``after_transient``
#: maxima leave out, s: ten 200 Hz periods after the x_c reset and the phase switch.
TRANSIENT = 0.05


def joint_motors(chain, joint: str) -> tuple[int, ...]:
    """Indices of the motors that drive arm joint ``joint`` (non-zero torque-map entries)."""
    A = np.asarray(chain.torque_map)  # motor torque = A @ joint torque
    j = chain.joint_index(joint)
    return tuple(int(i) for i in np.flatnonzero(np.abs(A[:, j]) > 0))


def _trapezoid(y: np.ndarray, dt: float) -> np.ndarray:
    """(5.18): dt (sum of the inner samples + half the two end samples), along axis 0."""
    if y.shape[0] < 2:
        return np.full(y.shape[1:], np.nan)
    return dt * (y[1:-1].sum(axis=0) + 0.5 * (y[0] + y[-1]))


def table_5_1(result, robot, reference, chain, window=TABLE_5_1_WINDOW) -> dict[str, Any]:
    """Table 5.1's quantities for one run of :func:`armctl.hardware.run_loop`.

    ``robot``: the controller's model (which arm joints are q_1..q_n); ``reference``: the
    joint reference the run tracked.  Returns per-joint lists keyed ``max_counts``,
    ``energy``, ``energy_joint`` (both motors), ``max_error``, ``mean_error``, plus
    ``window`` and ``samples``; ``max_counts_time_s`` and ``max_error_time_s``, when each
    maximum is reached; ``after_transient``: the maxima over the window without its first
    :data:`TRANSIENT` s (``window``, ``max_counts``, ``max_error``); and
    ``gravity_hold_max_counts``: the largest counts the model's gravity compensation alone
    needs over the window, at the measured angles (the level that holds the arm up).
    """
    from ..hardware import joint_map

    start, stop = (float(x) for x in window)
    t = np.asarray(result.t, dtype=float)
    eps = 1e-9 * max(1.0, float(t[-1]) if t.size else 1.0)
    m = (t > start + eps) & (t <= stop + eps)
    # (5.18) integrates from t = 5 on: the window's first sample is at t = start
    mi = (t >= start - eps) & (t <= stop + eps)
    if not m.any():
        raise InputError(
            f"Table 5.1: the run ({t[-1] if t.size else 0:g} s) has no samples in "
            f"({start:g}, {stop:g}] s"
        )
    jmap = joint_map(robot, chain)
    counts = np.asarray(result.counts, dtype=float)
    current_mA = np.asarray(jax.vmap(chain.current_from_counts)(jnp.asarray(counts[mi])))
    volts = np.asarray([float(mo.nominal_voltage) for mo in chain.motors])
    dt = 1.0 / float(result.rate)
    motor_energy = _trapezoid(np.abs(current_mA) * 1e-3, dt) * volts
    ref = jax.vmap(reference.sample)(jnp.asarray(t[m]))
    err = np.abs(np.asarray(result.q, dtype=float)[m] - np.asarray(ref.q))
    out: dict[str, Any] = {
        "window": [start, stop],
        "samples": int(m.sum()),
        "energy_samples": int(mi.sum()),
        "joints": list(jmap.names),
        "motors": [],
        "max_counts": [],
        "energy": [],
        "energy_joint": [],
        "max_error": err.max(axis=0).tolist(),
        "mean_error": err.mean(axis=0).tolist(),
    }
    late = m & (t > start + TRANSIENT + eps)
    q_meas = np.asarray(result.q, dtype=float)
    from ..robots import gravity_torque

    def hold(q):  # the counts of the model's gravity torque alone, on every motor
        return chain.counts(chain.embed(gravity_torque(robot, q), jmap.names), saturate=False)

    g = np.abs(np.asarray(jax.vmap(hold)(jnp.asarray(q_meas[m]))))
    tm = t[m]
    ref_late = jax.vmap(reference.sample)(jnp.asarray(t[late]))
    late_err = np.abs(q_meas[late] - np.asarray(ref_late.q))
    out["max_error_time_s"] = [float(tm[i]) for i in np.argmax(err, axis=0)]
    out["max_counts_time_s"] = []
    out["gravity_hold_max_counts"] = []
    out["after_transient"] = {
        "window": [start + TRANSIENT, stop],
        "max_counts": [],
        "max_error": late_err.max(axis=0).tolist() if late.any() else [],
    }
    for name in jmap.names:
        idx = list(joint_motors(chain, name))
        out["motors"].append([chain.motor_names[i] for i in idx])
        c = np.abs(counts[m][:, idx]).max(axis=1)
        out["max_counts"].append(float(c.max()))
        out["max_counts_time_s"].append(float(tm[int(np.argmax(c))]))
        out["gravity_hold_max_counts"].append(float(g[:, idx].max()))
        if late.any():
            out["after_transient"]["max_counts"].append(float(np.abs(counts[late][:, idx]).max()))
        e = motor_energy[idx]
        out["energy"].append(float(e.mean()))
        out["energy_joint"].append(float(e.sum()))
    return out


#: :func:`input_oscillation`'s band, Hz: above the references' content (the circle's
#: 1/15 Hz, the set-point phase's 0.05 Hz and their first harmonics) up to Nyquist at 200 Hz
OSCILLATION_BAND = (5.0, 100.0)
#: :func:`input_oscillation` starts this long after the window opens (the x_c reset's
#: transient at the phase switch is not an oscillation), s
OSCILLATION_SETTLE = 1.0
#: :func:`input_oscillation` tapers this much of each end of its window, s
EDGE = 0.5


def input_oscillation(t, u, window, band=OSCILLATION_BAND) -> dict[str, Any]:
    """The oscillation of each input in a frequency band: peak to peak of ``u`` (k, n)
    band-passed to ``band`` (Hz) over ``window`` (s), and the frequency of its largest
    spectral line there.

    The band-pass is exact in the DFT of the window's samples (linear trend removed, the
    ends tapered over :data:`EDGE` s, the bins outside ``band`` zeroed, transformed back;
    the peak to peak is read inside the tapers): zero phase, no filter transient.  A
    metric weighted toward the Nyquist frequency (the second difference of u over 4, gain
    sin^2(pi f / f_s)) weighs an oscillation at a tenth of it ten times less; this one
    weighs every frequency in the band alike.  Returns ``band_hz``, ``window``, ``peak_to_peak`` (per input, the unit of
    ``u``) and ``frequency_hz`` (per input; NaN for a flat input).
    """
    t, u = np.asarray(t, dtype=float), np.asarray(u, dtype=float)
    start, stop = (float(x) for x in window)
    m = (t >= start - 1e-9) & (t <= stop + 1e-9)
    n = u.shape[1]
    out: dict[str, Any] = {"band_hz": [float(b) for b in band], "window": [start, stop]}
    if m.sum() < 8:
        out.update(peak_to_peak=[float("nan")] * n, frequency_hz=[float("nan")] * n)
        return out
    tw, uw = t[m], u[m]
    dt = float(np.median(np.diff(tw)))
    # the linear trend removed and the ends tapered to 0 over EDGE s (raised cosine), so the
    # DFT's periodic extension has no jump to leak into the band; the peak to peak is read
    # where the taper is 1
    x = tw - tw[0]
    trend = np.polyfit(x, uw, 1)
    rest = uw - (np.outer(x, trend[0]) + trend[1])
    ramp = np.clip(np.minimum(x, x[-1] - x) / EDGE, 0.0, 1.0)
    rest = rest * (0.5 - 0.5 * np.cos(np.pi * ramp))[:, None]
    inner = ramp >= 1.0
    spec = np.fft.rfft(rest, axis=0)
    f = np.fft.rfftfreq(len(tw), dt)
    half = 0.5 / (len(tw) * dt)  # half a bin: the Nyquist bin of a 200 Hz loop is "100 Hz"
    keep = (f >= band[0] - half) & (f <= band[1] + half)
    spec[~keep] = 0.0
    passed = np.fft.irfft(spec, n=len(tw), axis=0)
    power = np.abs(spec)
    peak = np.argmax(power, axis=0)
    flat = power.max(axis=0) <= 1e-12 * max(1.0, float(np.abs(uw).max()))
    kept = passed[inner] if inner.any() else passed
    out["peak_to_peak"] = (kept.max(axis=0) - kept.min(axis=0)).tolist()
    out["frequency_hz"] = np.where(flat, np.nan, f[peak]).tolist()
    return out


#: Table 5.1 as printed (000 L1474-L1487): the thesis's *measured* experiment, for
#: comparison only.  Columns: saturated (5.14), non-saturated (5.15)/(5.17).
THESIS_TABLE_5_1: dict[str, dict[str, list[float]]] = {
    "saturated": {
        "max_counts": [2128, 12122, 15646],
        "energy": [24.04, 16.60, 75.23],
        "max_error": [3.00e-4, 2.67e-2, 3.29e-2],
        "mean_error": [2.17e-4, 1.50e-2, 1.85e-2],
    },
    "non-saturated": {
        "max_counts": [2094, 15800, 16000],
        "energy": [23.48, 16.83, 56.30],
        "max_error": [1.90e-3, 1.06e-2, 6.39e-2],
        "mean_error": [1.90e-3, 5.40e-3, 4.13e-2],
    },
}
