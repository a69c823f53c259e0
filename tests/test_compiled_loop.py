"""The pieces the MuJoCo loop adds to the compiled code (systems/compiled_loop.py, compiled.mass_matrices),
each against what the Drake diagram computes: they run without the mujoco package."""
import numpy as np
import pytest
from pydrake.systems.primitives import SymbolicVectorSystem

from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.diagrams.scenario import load_scenario
from heavyarm.systems.compiled import ChainModel
from heavyarm.systems.compiled_loop import compile_expressions
from heavyarm.systems.disturbances import disturbance, joint_friction, symbolic_disturbance
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.kinematics import JOINT_NAMES, Q_LOWER, Q_UPPER


@pytest.mark.parametrize("form", ["tanh", "sign", "threshold"])
def test_compiled_disturbance_is_the_cxx_block_bit_for_bit(form):
    """f_dis and the plant's friction as the diagram's C++ SymbolicVectorSystem evaluates them, and as
    the numpy functions of section 4 give them (to rounding), at random states and times, joints at
    rest included (an operator or a branch of the sign forms compiled wrong fails)."""
    s = load_scenario("paper", overrides={"disturbance.sign_form": form, "plant.f_v": 3.0, "plant.f_s": 7.0})
    expr = symbolic_disturbance(s.disturbance, s.plant)
    f, c = compile_expressions(expr["output"], expr["time"], expr["input"])
    block = SymbolicVectorSystem(**expr)
    ctx = block.CreateDefaultContext()
    rng = np.random.default_rng(3)
    out = np.zeros(6)
    for k in range(100):
        x = rng.normal(size=12) * np.r_[np.ones(6), np.full(6, 3e-3)]
        if k % 4 == 0:
            x[6:] = 0.0
        t = 10 * rng.random()
        block.get_input_port().FixValue(ctx, x)
        ctx.SetTime(t)
        f(t, x, c, out)
        assert np.array_equal(out, block.get_output_port().Eval(ctx))
        numpy = -(disturbance(t, x[:6], x[6:], s.disturbance) + joint_friction(x[6:], 3.0, 7.0, s.plant.v_s))
        np.testing.assert_allclose(out, numpy, rtol=1e-12, atol=1e-9)


def test_compiled_mass_matrices_are_drakes():
    """The Lyapunov check's D(q) of a whole log in one compiled call: Drake's CalcMassMatrix at every row."""
    model = ArmModel(make_model_plant(611.6, [1.2, 0.9, 1.1, 1.0, 0.8, 1.3]))
    Q = np.random.default_rng(7).uniform(Q_LOWER, Q_UPPER, size=(40, 6))
    D = ChainModel(model.plant, JOINT_NAMES).mass_matrices(Q)
    ref = np.array([model.mass_matrix(q) for q in Q])
    assert np.abs(D - ref).max() <= 1e-12 * np.abs(ref).max()


def test_compiled_mass_matrices_are_six_unit_accelerations_bit_for_bit():
    """``compiled.mass_matrices`` computes each row's poses once and leaves out what is zero at rest: it
    is still column j = Newton-Euler (``compiled._rnea``) of the unit acceleration e_j at rest without
    gravity, bit for bit, at random poses of a scaled arm and at the joint limits (a term dropped that
    is not zero, a body inboard of j counted, or a sum in another order, fails; the logged V of bound
    (40), stored to 10 digits, then stays what the committed reports hold)."""
    from heavyarm.systems.compiled import _rnea
    model = ArmModel(make_model_plant(611.6, [1.2, 0.9, 1.1, 1.0, 0.8, 1.3]))
    chain = ChainModel(model.plant, JOINT_NAMES)
    Q = np.vstack([np.random.default_rng(11).uniform(Q_LOWER, Q_UPPER, size=(200, 6)), Q_LOWER, Q_UPPER])
    D = chain.mass_matrices(Q)
    zero = np.zeros(6)
    for k, q in enumerate(Q):
        for j in range(6):
            a, tau = np.zeros(6), np.zeros(6)
            a[j] = 1.0
            _rnea(chain.flat, 6, np.ascontiguousarray(q), zero, a, 0.0, tau)
            assert np.array_equal(D[k, :, j], tau), (k, j)
