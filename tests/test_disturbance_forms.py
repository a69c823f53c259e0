"""Section 4's f_dis without rounding noise (ERRATA R4): the sign forms, and one definition for the
numpy and the symbolic (C++) evaluators."""
import numpy as np
import pytest
from pydrake.symbolic import MakeVectorVariable, Variable
from pydrake.systems.primitives import SymbolicVectorSystem

from heavyarm.systems.disturbances import (SIGN_FORMS, DisturbanceParams, applied_force_expressions, disturbance,
                                           joint_friction)

F_V, F_S, V_S = 0.1, 0.5, 1e-3
AT_REST = np.array([1e-23, -3e-23, 0.0, 2e-22, -1e-23, 5e-24])    # a held joint's qdot: rounding noise


def numeric_applied(t, qd, p):
    return -(disturbance(t, np.zeros(6), qd, p) + joint_friction(qd, F_V, F_S, V_S))


@pytest.mark.parametrize("form", SIGN_FORMS)
def test_symbolic_expression_equals_numpy(form):
    """Catches the two evaluators drifting apart (the recipe's C++ system and the Python source)."""
    p = DisturbanceParams(sign_form=form, sign_velocity=2e-3)
    x, t = MakeVectorVariable(12, "x"), Variable("t")
    exprs = applied_force_expressions(t, x[6:], p, F_V, F_S, V_S)
    system = SymbolicVectorSystem(time=t, input=x, output=exprs)
    ctx = system.CreateDefaultContext()
    rng = np.random.default_rng(4)
    for k in range(20):
        qd = rng.choice([1e-23, 1e-4, 1.5e-3, 3e-3, 0.4], 6) * rng.choice([-1, 1], 6)
        tk = 0.173 * k
        env = {t: tk, **{x[6 + i]: qd[i] for i in range(6)}}
        sym = np.array([e.Evaluate(env) for e in exprs])
        assert np.allclose(sym, numeric_applied(tk, qd, p), rtol=1e-14, atol=1e-12)
        ctx.SetTime(tk)
        system.get_input_port().FixValue(ctx, np.concatenate([np.zeros(6), qd]))
        assert np.allclose(system.get_output_port().Eval(ctx), sym, rtol=1e-14, atol=1e-12)


def test_sign_term_at_rest_and_in_motion():
    """At rest the literal sign injects +-10 N of rounding noise; the argued forms inject nothing.
    In motion (|qd| >> v0) every form is the paper's 10 sign(qd).  Catches a threshold in the wrong
    units (e.g. v0 = 1 read as mm/s would be 1e-3 here, or v0 applied to q instead of qd)."""
    only_sign = dict(viscous_gain=0.0, periodic_amplitude=0.0)
    literal = disturbance(0.0, np.zeros(6), AT_REST, DisturbanceParams(**only_sign))
    assert np.allclose(np.abs(literal[AT_REST != 0]), 10.0)
    moving = np.array([0.05, -0.02, 0.03, -1.5, 1.0, -0.01])
    for form in ("tanh", "threshold"):
        p = DisturbanceParams(sign_form=form, **only_sign)
        assert np.abs(disturbance(0.0, np.zeros(6), AT_REST, p)).max() < 1e-15
        assert np.allclose(disturbance(0.0, np.zeros(6), moving, p), 10 * np.sign(moving), rtol=1e-4)
    # the smooth form is continuous: half the gain at v = v0 atanh(0.5)
    p = DisturbanceParams(sign_form="tanh", **only_sign)
    v = np.full(6, 1e-3 * np.arctanh(0.5))
    assert np.allclose(disturbance(0.0, np.zeros(6), v, p), 5.0)


def test_bad_sign_form_is_rejected():
    with pytest.raises(ValueError, match="sign_form"):
        disturbance(0.0, np.zeros(6), np.zeros(6), DisturbanceParams(sign_form="smooth"))
    with pytest.raises(ValueError, match="sign_velocity"):
        disturbance(0.0, np.zeros(6), np.zeros(6), DisturbanceParams(sign_form="tanh", sign_velocity=0.0))
