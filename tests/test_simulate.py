"""The 2 kHz closed-loop simulator (Sec. 3.4 control on the Eq. 3.1 plant)."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexshape.families.elementary import bang_bang
from flexshape.plants.arm.batch import simulate_batch, simulate_batch_summary
from flexshape.plants.arm.control import computed_torque
from flexshape.plants.arm.model import default_robot, full_dynamics
from flexshape.plants.arm.modes import robot_modes, system_matrix
from flexshape.plants.arm.simulator import Reference, plant_derivative, reference_from_profiles, simulate
from flexshape.validate import InputError

ROBOT = default_robot()


def _hold_reference(seconds, start=(0.0, 0.0)):
    n = int(seconds * 2000) + 1
    z = np.zeros((n, 2))
    return Reference(np.arange(n) / 2000.0, z + np.asarray(start), z.copy(), z.copy(), 0.0, 2000.0)


def test_jitted_plant_equals_numpy_model():
    rng = np.random.default_rng(0)
    for _ in range(50):
        x, u = rng.normal(scale=2.0, size=8), rng.normal(size=2)
        np.testing.assert_allclose(plant_derivative(ROBOT, x, u), full_dynamics(ROBOT, x, u), rtol=1e-10, atol=1e-10)


def test_first_sample_torque_is_the_control_law():
    p = bang_bang(6.0, 6.0)
    ref = reference_from_profiles(p, p, hold_s=0.01)
    res = simulate(ROBOT, ref)
    k = 7
    x = np.concatenate([res.theta[k], res.dtheta[k]])
    np.testing.assert_allclose(
        res.torque[k], computed_torque(ROBOT, x, ref.position[k], ref.velocity[k], ref.acceleration[k]), rtol=1e-12, atol=1e-14
    )


def _solve_ivp_zoh(robot, res):
    """Integrate the plant through the simulator's own held torques, tightly."""
    h = 1.0 / robot.gains.rate_hz
    x = np.concatenate([res.theta[0], res.dtheta[0]])
    out = [x]
    for u in res.torque[:-1]:
        sol = solve_ivp(lambda t, y: full_dynamics(robot, y, u), (0.0, h), x, method="DOP853", rtol=1e-11, atol=1e-12)
        x = sol.y[:, -1]
        out.append(x)
    return np.array(out)


def test_rk4_matches_solve_ivp_with_the_same_zoh_torques():
    """Default step (1 RK4 step per 0.5 ms period) vs DOP853 at rtol 1e-11; 4th-order convergence."""
    p = bang_bang(6.0, 45.0)  # the hardest move: 0.73 s, peak motor rates ~16 rad/s
    ref = reference_from_profiles(p, p, hold_s=0.15)
    errors = []
    for substeps in (1, 2):
        res = simulate(ROBOT, ref, substeps=substeps)
        exact = _solve_ivp_zoh(ROBOT, res)
        errors.append(np.max(np.abs(exact - np.column_stack([res.theta, res.dtheta])), axis=0))
    assert np.all(errors[0][:4] < 5e-5)  # rad
    assert np.all(errors[0][4:] < 1e-4)  # rad/s
    assert np.max(errors[0]) / np.max(errors[1]) > 10  # RK4: 16x per halving


def test_batch_equals_single():
    refs = [reference_from_profiles(bang_bang(6.0, a), bang_bang(6.0, a), hold_s=h) for a, h in ((6.0, 0.3), (20.0, 0.6), (45.0, 0.2))]
    batch = simulate_batch(ROBOT, refs)
    for ref, b in zip(refs, batch, strict=True):
        s = simulate(ROBOT, ref)
        assert b.t.size == ref.n
        np.testing.assert_allclose(b.theta, s.theta, rtol=0, atol=1e-12)
        np.testing.assert_allclose(b.endpoint_acceleration, s.endpoint_acceleration, rtol=0, atol=1e-10)


def test_robot_at_rest_has_no_spurious_acceleration():
    """Held at rest, nothing moves: no sign() chatter appears as acceleration."""
    res = simulate(ROBOT, _hold_reference(5.0))
    assert np.max(np.abs(res.ddtheta)) == 0.0
    assert np.max(res.endpoint_acceleration) == 0.0


def test_settled_tail_has_no_chatter():
    """After a move the tail is quiet: no sample-rate sign flips of the rates, |OB''| decays below 0.3 m/s^2."""
    p = bang_bang(6.0, 6.0)
    res = simulate(ROBOT, reference_from_profiles(p, p, hold_s=12.0, start=(0.0, 0.0)))
    tail = res.t > res.t[-1] - 2.0
    a = res.endpoint_acceleration[tail]
    assert np.max(a) < 0.1 * 0.3
    assert np.max(a[-1000:]) < 0.1 * np.max(a[:1000])  # decaying, not a friction limit cycle
    for j in range(4):
        flips = np.count_nonzero(np.diff(np.sign(res.dtheta[tail, j])) != 0)
        assert flips <= 8  # chatter would flip ~4000 times in 2 s


def test_links_settle_within_the_friction_dead_band():
    """At rest each link balances spring against friction: |theta_l - theta_m/r| <= d/k."""
    p = bang_bang(6.0, 6.0)
    res = simulate(ROBOT, reference_from_profiles(p, p, hold_s=12.0))
    final = res.theta[-1]
    assert abs(final[2] - 6.0) < 1e-3 and abs(final[3] - 6.0) < 1e-3
    assert abs(final[0] - 1.2) <= ROBOT.d1 / ROBOT.k5
    assert abs(final[1] - 1.2) <= ROBOT.d2 / ROBOT.k6


def test_free_oscillation_matches_linearized_frequency():
    """A small free oscillation along each mode shape oscillates at Im(lambda) of Eq. 3.41 within 1 %."""
    robot = dataclasses.replace(ROBOT, d1=0.0, d2=0.0, d3=0.0, d4=0.0)  # Coulomb is not in the linearization
    lam, vec = np.linalg.eig(system_matrix(robot, 0.0))
    for w, seconds in zip(robot_modes(robot, 0.0).modes_rad_s[0], (20.0, 5.0), strict=True):
        i = int(np.argmin(np.abs(lam - complex(lam[np.argmin(np.abs(lam.imag - w))]))))
        x0 = np.real(vec[:, i])
        x0 *= 1e-3 / np.max(np.abs(x0[:4]))
        res = simulate(robot, _hold_reference(seconds), x0=x0)
        y, t = res.theta[:, 1], res.t
        zc = np.nonzero(np.diff(np.sign(y)) != 0)[0]
        tz = t[zc] - y[zc] * (t[zc + 1] - t[zc]) / (y[zc + 1] - y[zc])
        measured = np.pi / np.mean(np.diff(tz))
        assert measured == pytest.approx(w, rel=0.01)


def test_torque_saturation_is_clipped_and_flagged():
    p = bang_bang(6.0, 6.0)
    assert not simulate(ROBOT, reference_from_profiles(p, p, hold_s=0.1)).torque_saturated
    p = bang_bang(6.0, 3000.0)
    res = simulate(ROBOT, reference_from_profiles(p, p, hold_s=0.1))
    assert res.torque_saturated
    assert np.max(np.abs(res.torque[:, 0])) == pytest.approx(2.47, rel=1e-15)
    assert np.max(np.abs(res.torque[:, 1])) == pytest.approx(1.35, rel=1e-15)


def test_rate_mismatch_is_an_input_error():
    p = bang_bang(6.0, 6.0)
    with pytest.raises(InputError, match="rate"):
        simulate(ROBOT, reference_from_profiles(p, p, rate_hz=1000.0, hold_s=0.1))


def test_reference_samples_the_exact_profile():
    p1, p2 = bang_bang(6.0, 6.0), bang_bang(-3.0, 20.0)
    ref = reference_from_profiles(p1, p2, hold_s=0.5, start=(1.0, -2.0))
    assert ref.profile_end_s == 2.0 and ref.t[-1] == pytest.approx(2.5, abs=1e-12)
    for j, (p, s) in enumerate(((p1, 1.0), (p2, -2.0))):
        pt = p.at(ref.t)
        np.testing.assert_allclose(ref.position[:, j], pt.position + s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ref.velocity[:, j], pt.velocity, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ref.acceleration[:, j], pt.acceleration, rtol=0, atol=1e-12)


def test_batch_summary_equals_full_batch():
    refs = [reference_from_profiles(bang_bang(6.0, a), bang_bang(6.0, a), hold_s=0.4) for a in (10.0, 30.0)]
    full = simulate_batch(ROBOT, refs)
    summary = simulate_batch_summary(ROBOT, refs)
    for i, f in enumerate(full):
        np.testing.assert_array_equal(summary.endpoint_acceleration[i], f.endpoint_acceleration)
        assert summary.torque_saturated[i] == f.torque_saturated
    longest = max(range(2), key=lambda i: refs[i].n)
    np.testing.assert_array_equal(summary.final_state[longest], np.concatenate([full[longest].theta[-1], full[longest].dtheta[-1]]))


@pytest.mark.parametrize("start", [(0.0, 0.0), (0.3, -1.25), 0.5])
def test_reference_equals_the_whole_array_shift_bit_for_bit(start):
    """Column-wise sampling with the start added once gives the first version's samples exactly.

    The first version sampled through ``Profile.at``; with the shaped profile's
    grid evaluator taken away, ``sample`` does too, and every bit must match.
    With it, the samples are the same profile to rounding (angle addition
    against the Chebyshev kernel: both within 2e-14 of the scale, so 4e-14).
    """
    import dataclasses

    from flexshape.families.elementary import trapezoid
    from flexshape.plants.arm.simulator import reference_from_profiles_reference
    from flexshape.shaping import ramped_sinusoid

    gridded, other = ramped_sinusoid(-6.0, 45.0, [3.63, 16.72], rho=0.435), trapezoid(5.0, 30.0, 4.0)
    shaped = dataclasses.replace(gridded, grid=None)
    for p1, p2 in ((shaped, shaped), (shaped, other), (other, shaped)):
        new = reference_from_profiles(p1, p2, hold_s=0.5, start=start)
        old = reference_from_profiles_reference(p1, p2, hold_s=0.5, start=start)
        for name in ("t", "position", "velocity", "acceleration"):
            a, b = getattr(new, name), getattr(old, name)
            assert a.shape == b.shape and a.flags.c_contiguous
            assert a.tobytes() == b.tobytes(), name
        assert (new.profile_end_s, new.rate_hz) == (old.profile_end_s, old.rate_hz)
    new = reference_from_profiles(gridded, other, hold_s=0.5, start=start)
    old = reference_from_profiles_reference(shaped, other, hold_s=0.5, start=start)
    for name, scale in (("position", 6.0), ("velocity", gridded.peak_velocity), ("acceleration", 45.0)):
        a, b = getattr(new, name), getattr(old, name)
        assert np.array_equal(a[:, 1], b[:, 1]), name  # the trapezoid has no grid evaluator
        assert np.max(np.abs(a[:, 0] - b[:, 0])) <= 4e-14 * scale, name


def test_controller_instants_are_shared_and_exact():
    """The reference's ``t`` is ``np.arange(n) / rate`` bit for bit, a read-only view of one grid for every window length."""
    from flexshape.plants.arm.simulator import _instants

    for n in (1, 2, 4096, 4097, 23762, 70001):
        t = _instants(n, 2000.0)
        assert t.tobytes() == (np.arange(n) / 2000.0).tobytes() and not t.flags.writeable
    assert _instants(23762, 2000.0).base is _instants(30000, 2000.0).base
    assert _instants(10, 1000.0)[-1] == 9 / 1000.0
