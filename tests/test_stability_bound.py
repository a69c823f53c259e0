"""Lemma 1 and bound (40) on constructed cases (issue 11 item 5; ERRATA S5-S7)."""
import numpy as np
import pytest

from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems import kinematics as kin
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law
from heavyarm.systems.stability import (SIGMA, bound_40, envelope_40, lemma1_sigma, lyapunov_check, lyapunov_V,
                                        task_inertia, to_law_units)

EPS, PHI, K = 35.0, 0.1, 10.0       # section 4: eps, phi, K = k1 + k2


def test_lemma1_constant_and_printed_bound():
    """sigma = max u (1 - tanh u) = 0.278465 (ERRATA S6); eps sigma phi / (2 lambda) = 0.487375 / lambda
    (ERRATA S7), and lambda uses lambda_min(K) and lambda_max(D_x), not the reverse."""
    assert lemma1_sigma() == pytest.approx(0.278465, abs=1e-6)
    assert SIGMA == pytest.approx(lemma1_sigma(), abs=1e-4)
    bound, lam = bound_40(EPS, PHI, np.diag([10.0, 30.0]), 4.0)
    assert lam == pytest.approx(10.0 / 4.0)
    assert bound == pytest.approx(0.487375 / lam, rel=1e-12)
    assert bound_40(EPS, PHI, K, 4.0, n_axes=6)[0] == pytest.approx(6 * bound)


def scalar_closed_loop(D, T=8.0, dt=1e-4):
    """D ds/dt = -rho(s) + d(t) per axis, d = 20 sin(pi t) (section 4's periodic amplitude), s0 = 1:
    eq. (31) with a diagonal D_x and C_x = 0."""
    rho = make_reaching_law("ipsmc", ReachingLawParams())
    s = np.ones(len(D))
    t = np.arange(int(T / dt)) * dt
    V = np.empty(len(t))
    for k, tk in enumerate(t):
        V[k] = lyapunov_V(s, np.diag(D))
        s = s + dt * (-rho(s) + 20 * np.sin(np.pi * tk)) / D
    return t, V


def test_bound_40_holds_and_is_tight_on_one_axis():
    """One axis of unit mass: max V after the transient is 0.968 of the bound (|s| 0.307 against
    0.312), and V stays under the envelope of eq. (40) throughout."""
    t, V = scalar_closed_loop(np.array([1.0]))
    bound, lam = bound_40(EPS, PHI, K, 1.0)
    late = V[t > 2.0].max()
    assert 0.9 * bound < late <= bound
    assert np.all(V <= envelope_40(t, V[0], bound, lam) * (1 + 1e-9) + 1e-12)


def test_printed_bound_misses_the_number_of_axes():
    """Two equal axes: the printed bound is exceeded (Lemma 1 per axis sums to 2 sigma phi), the
    n-axis bound holds.  Catches a check that silently uses the printed bound as a guarantee."""
    t, V = scalar_closed_loop(np.array([1.0, 1.0]))
    late = V[t > 2.0].max()
    printed = bound_40(EPS, PHI, K, 1.0)[0]
    assert late > 1.5 * printed
    assert late <= bound_40(EPS, PHI, K, 1.0, n_axes=2)[0]


def test_lyapunov_check_on_the_arm_in_both_unit_systems():
    """V = 1/2 s^T D_x s with D_x from the mass matrix and the inverse task Jacobian, by hand; the
    N-mm-s reading gives V in N mm = 1e3 V in J; the bound on the arm is not informative: it
    allows |s| of about 17 m/s and its rate lambda is about 1e-5 /s (a time constant of hours)."""
    model = ArmModel(make_model_plant())
    q = np.tile(kin.Q_HOME + np.array([0.2, 0, 0, 1.0, 1.0, 0]), (3, 1))
    s = np.array([[0.01, -0.02, 0.005, 1e-3, -2e-3, 0.004]] * 3)
    Ji = np.linalg.inv(kin.task_jacobian(q[0]))
    D, _, _ = model.terms(q[0], np.zeros(6), np.zeros(6))
    V_hand = 0.5 * s[0] @ (Ji.T @ D @ Ji) @ s[0]
    si = lyapunov_check(model, [0.0, 1.0, 2.0], q, s, EPS, PHI, K, "si")
    mm = lyapunov_check(model, [0.0, 1.0, 2.0], q, s, EPS, PHI, K, "mm")
    assert si.V[0] == pytest.approx(V_hand, rel=1e-10)
    assert mm.V[0] == pytest.approx(1e3 * V_hand, rel=1e-10)
    lam_max = np.linalg.eigvalsh(Ji.T @ D @ Ji)[-1]
    assert si.lam == pytest.approx(K / lam_max, rel=1e-10)
    assert si.lam < 1e-4 and si.s_bound > 10.0 and si.holds and si.tightness < 1e-4
    s_mm, D_mm = to_law_units(s[0], task_inertia(model, q[0]), "mm")
    assert np.allclose(s_mm[:3], 1e3 * s[0][:3]) and D_mm[0, 0] == pytest.approx(1e-3 * (Ji.T @ D @ Ji)[0, 0])
