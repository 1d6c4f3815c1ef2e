"""The canvas contact: zero force apart, no penetration beyond the compliance, springs in
series, friction against the slip, damping without pull, the arm's torque J^T F, ink."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.contact import (
    Canvas,
    MarkerHolder,
    contact_torque,
    deposit,
    marker_contact,
    tool_contact,
)
from armctl.errors import InputError
from armctl.references import CanvasFrame
from armctl.robots import get_robot
from helpers import ALGEBRAIC, ROUNDOFF

#: 0.25 N is k_c times the difference of two lengths of 4 mm that differ by 1e-5 m: the
#: cancellation costs three of round-off's digits (observed: 2e-12, relative)
CANCELLED_FORCE_RTOL = 1e-9

X0 = math.sqrt(0.48**2 - 0.2**2)
FRAME = CanvasFrame(origin=(X0, 0.0, 0.0))
I3 = jnp.eye(3)  # marker along world x: perpendicular to the canvas


def contact_at(gap, canvas=None, marker=None, R=I3, v=(0.0, 0.0, 0.0), t=None):
    """The tool point ``gap`` m in front of the canvas plane (< 0: behind it)."""
    canvas = canvas or Canvas(frame=FRAME, friction=0.0, damping=0.0)
    marker = marker or MarkerHolder()
    p = jnp.asarray([X0 - gap, 0.05, -0.3])
    return marker_contact(canvas, marker, jnp.asarray(R), p, jnp.asarray(v), t)


@pytest.mark.parametrize("gap", [0.0041, 0.01, 0.2])
def test_no_force_when_apart(gap):
    c = contact_at(gap)  # the free tip sticks out 4 mm: apart for gaps above that
    assert float(c.normal_force) == 0.0
    np.testing.assert_array_equal(c.force, 0.0)
    assert not bool(c.in_contact) and float(c.compression) == 0.0
    assert float(c.penetration) < 0


def test_no_force_when_apart_even_moving_towards_the_canvas():
    canvas = Canvas(frame=FRAME, damping=500.0, friction=0.3)
    c = contact_at(0.0045, canvas=canvas, v=(0.5, 0.2, 0.0))
    assert float(c.normal_force) == 0.0


def test_springs_in_series_at_normal_incidence():
    ks, kc = 300.0, 2.0e4
    m = MarkerHolder(stiffness=ks, travel=0.01)
    for d0 in (1e-3, 3e-3, 6e-3):
        c = contact_at(m.extension - d0, marker=m)
        assert float(c.free_penetration) == pytest.approx(d0, abs=ALGEBRAIC)
        assert float(c.normal_force) == pytest.approx(ks * kc / (ks + kc) * d0, rel=ALGEBRAIC)
        # the spring takes almost all of the motion; the board is pressed in by F / k_c only
        assert float(c.penetration) == pytest.approx(float(c.normal_force) / kc, rel=ALGEBRAIC)
        assert float(c.compression) == pytest.approx(float(c.normal_force) / ks, rel=ALGEBRAIC)


@pytest.mark.parametrize("d0", [0.5e-3, 2e-3, 4.9e-3, 5.5e-3, 8e-3, 12e-3])
def test_no_penetration_beyond_the_compliance(d0):
    canvas = Canvas(frame=FRAME, friction=0.0, damping=0.0)
    m = MarkerHolder(preload=0.1)
    c = contact_at(float(m.extension) - d0, canvas=canvas, marker=m)
    F, d, delta = float(c.normal_force), float(c.penetration), float(c.compression)
    assert F == pytest.approx(float(canvas.stiffness) * max(d, 0.0), rel=ALGEBRAIC, abs=ALGEBRAIC)
    assert 0.0 <= delta <= float(m.travel) + ROUNDOFF
    assert d <= d0 + ROUNDOFF
    # within the spring's travel the board is pressed by at most what the spring's end force
    # asks of it; beyond the end stop, by the excess over the travel
    limit = float(m.max_spring_force) / float(canvas.stiffness) + max(d0 - float(m.travel), 0.0)
    assert d <= limit + ALGEBRAIC
    if d0 > float(m.travel) + float(m.max_spring_force) / float(canvas.stiffness):
        assert delta == pytest.approx(float(m.travel))  # on the end stop: rigid
        assert d == pytest.approx(d0 - float(m.travel), abs=ALGEBRAIC)


def test_preload_keeps_the_spring_closed_until_it_is_exceeded():
    m = MarkerHolder(preload=0.5)
    kc = 2.0e4
    light = contact_at(float(m.extension) - 0.5 / kc * 0.5, marker=m)  # 0.25 N asked
    assert float(light.compression) == 0.0
    assert float(light.normal_force) == pytest.approx(0.25, rel=CANCELLED_FORCE_RTOL)
    heavy = contact_at(float(m.extension) - 3e-3, marker=m)
    assert float(heavy.compression) > 0 and float(heavy.axial_force) > 0.5


def test_tilted_marker_balance_and_the_force_stays_normal():
    a = 0.4  # rad about world z: the PERA's shoulder yaw at the circle's side
    R = jnp.asarray([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    m = MarkerHolder(travel=0.02)
    tilted = contact_at(0.0, marker=m, R=R)
    # the free tip reaches e cos(a) into the board; pulling it back by that along the normal
    # takes delta = d0 / cos(a) along the tilted axis, and the axial balance
    # k_s delta = F_n cos(a) gives F_n = k_c k_s d0 / (k_s + k_c cos^2 a)
    ks, kc, e = float(m.stiffness), 2.0e4, float(m.extension)
    d0 = e * math.cos(a)
    assert float(tilted.free_penetration) == pytest.approx(d0, rel=ALGEBRAIC)
    assert float(tilted.normal_force) == pytest.approx(
        kc * ks * d0 / (ks + kc * math.cos(a) ** 2), rel=ALGEBRAIC
    )
    f = np.asarray(tilted.force)
    np.testing.assert_allclose(f[1:], 0.0, atol=ALGEBRAIC)  # frictionless: along -n only
    assert f[0] < 0


def test_friction_opposes_the_slip_and_is_bounded_by_mu_fn():
    mu = 0.3
    canvas = Canvas(frame=FRAME, friction=mu, damping=0.0, slip_velocity=1e-3)
    for v in ((0.0, 0.1, 0.0), (0.0, -0.05, 0.02), (0.0, 1e-4, 0.0)):
        c = contact_at(0.0, canvas=canvas, v=v)
        ft = np.asarray(c.friction)
        vt = np.asarray(v)
        assert float(np.dot(ft, vt)) < 0  # against the slip
        assert np.linalg.norm(ft) <= mu * float(c.normal_force) + ALGEBRAIC
        assert ft[0] == pytest.approx(0.0, abs=ALGEBRAIC)  # tangential
    fast = contact_at(0.0, canvas=canvas, v=(0.0, 0.1, 0.0))
    assert np.linalg.norm(np.asarray(fast.friction)) == pytest.approx(
        mu * float(fast.normal_force), rel=1e-3
    )


def test_damping_resists_approach_and_never_pulls():
    canvas = Canvas(frame=FRAME, friction=0.0, damping=50.0)
    still = float(contact_at(0.0, canvas=canvas).normal_force)
    pressing = float(contact_at(0.0, canvas=canvas, v=(0.05, 0, 0)).normal_force)
    leaving = float(contact_at(0.0, canvas=canvas, v=(-0.05, 0, 0)).normal_force)
    quick_leave = float(contact_at(0.0, canvas=canvas, v=(-5.0, 0, 0)).normal_force)
    assert pressing > still > leaving >= 0.0
    assert quick_leave == 0.0


def test_offset_tilt_and_arrival_move_the_surface():
    base = Canvas(frame=FRAME, friction=0.0, damping=0.0)
    far = Canvas(frame=FRAME, friction=0.0, damping=0.0, offset=0.003)
    assert float(contact_at(0.0, canvas=far).normal_force) < float(
        contact_at(0.0, canvas=base).normal_force
    )
    p = jnp.asarray([X0, 0.1, 0.0])
    tilted = Canvas(frame=FRAME, tilt=(0.0, 0.01))  # about the vertical v axis
    assert float(tilted.depth(p)) == pytest.approx(
        0.1 * math.sin(0.01), rel=ALGEBRAIC
    )  # +u side nearer
    arriving = Canvas(frame=FRAME, present_from=10.0, arrival=1.0, approach=0.02)
    assert not bool(arriving.present(8.9)) and bool(arriving.present(9.5))
    assert float(arriving.offset_at(9.5)) == pytest.approx(0.01)
    assert float(arriving.offset_at(10.5)) == pytest.approx(0.0)
    c = contact_at(0.0, canvas=arriving, t=5.0)
    assert float(c.normal_force) == 0.0


def test_contact_torque_is_the_virtual_work_of_the_force():
    robot = get_robot("pera3")
    canvas = Canvas(frame=FRAME, friction=0.3)
    marker = MarkerHolder()
    q = jnp.asarray([0.01, 0.3, 1.5])
    qd = jnp.asarray([0.0, 0.2, -0.1])
    c = tool_contact(canvas, marker, robot, q, qd)
    assert float(c.normal_force) > 0
    tau = contact_torque(robot, q, c)
    # tau . dq = F . d(tip) for a small dq, the tip held at its offset along the marker
    r_local = np.asarray(robot.tool_frame(q)[:3, :3]).T @ np.asarray(
        c.tip - robot.tool_frame(q)[:3, 3]
    )

    def tip(q):
        T = robot.tool_frame(q)
        return T[:3, :3] @ jnp.asarray(r_local) + T[:3, 3]

    J = jax.jacfwd(tip)(q)
    np.testing.assert_allclose(tau, J.T @ c.force, atol=ALGEBRAIC)


def test_validation():
    with pytest.raises(InputError, match="stiffness"):
        Canvas(stiffness=0.0)
    with pytest.raises(InputError, match="friction"):
        Canvas(friction=-0.1)
    with pytest.raises(InputError, match="unit vector"):
        MarkerHolder(axis=(2.0, 0.0, 0.0))
    with pytest.raises(InputError, match="travel"):
        MarkerHolder(travel=-1e-3)


def test_ink_where_the_force_exceeds_the_threshold():
    canvas = Canvas(frame=FRAME)
    t = np.arange(6) * 0.005
    tips = np.stack([np.full(6, X0), np.linspace(0, 0.05, 6), np.full(6, -0.3)], axis=1)
    force = np.array([0.0, 0.3, 0.5, 0.1, 0.4, 0.4])
    ink = deposit(canvas, t, tips, force, 0.2)
    np.testing.assert_array_equal(ink.inked, [False, True, True, False, True, True])
    strokes = ink.strokes()
    assert [len(s) for s in strokes] == [2, 2]
    np.testing.assert_allclose(ink.points[:, 1], -0.3)
    np.testing.assert_allclose(ink.window(0.004, 0.016).t, t[1:4])
