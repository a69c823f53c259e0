"""The optimised hot path equals the plain one: fused kinematics, structured solves, the model torque
and the scalar reaching laws against their plain formulas (the recipe's blocks are held against
their numpy mathematics in test_recipe.py)."""
import dataclasses

import numpy as np
import pytest

from conftest import random_joint_vectors
from heavyarm.systems import kinematics as kin
from heavyarm.systems import reaching_laws as rl
from heavyarm.systems.dynamics import ArmModel


@pytest.mark.parametrize("frame", kin.FRAMES)
def test_fused_kinematics_equal_the_plain_functions(frame):
    rng = np.random.default_rng(0)
    for q in random_joint_vectors(300, seed=12):
        y, J = kin.task_kinematics(q, frame)
        assert np.allclose(y, kin.task_coordinates(q, frame), rtol=0, atol=1e-13)
        assert np.allclose(J, kin.task_jacobian(q, frame), rtol=0, atol=1e-13)
        v, w = rng.normal(size=(2, 6))
        plain = kin._position_bilinear_flange(q, v, w) + (A6n(q, v, w) if frame == "tool" else 0)
        assert np.allclose(kin.task_hessian_bilinear(q, v, w, frame)[:3], plain, rtol=0, atol=1e-12)
        r = rng.normal(size=6)
        assert np.allclose(kin.solve_task_jacobian(J, r), np.linalg.solve(J, r), rtol=1e-12, atol=1e-12)
        assert np.allclose(kin.tool_rotation(q), kin.forward_kinematics(q, "tool")[:3, :3], atol=1e-14)
        assert np.allclose(kin.tool_rotate(q, r[:3]), kin.tool_rotation(q) @ r[:3], atol=1e-13)


def A6n(q, v, w):
    return kin.A6 * kin._n_bilinear(q, v, w)


def test_joint_forces_equal_mass_matrix_bias_and_gravity(model_plant):
    from heavyarm.diagrams.recipe.plant import make_model_plant
    model = ArmModel(make_model_plant())
    rng = np.random.default_rng(1)
    for q in random_joint_vectors(100, seed=13):
        v, w, a = rng.normal(size=(3, 6)) * [0.1, 0.02, 0.02, 0.5, 0.5, 0.02]
        D, Cw, G = model.terms(q, v, w)
        expected = D @ a + Cw + G
        assert np.allclose(model.joint_forces(q, v, w, a), expected, rtol=1e-12, atol=1e-9)
    # C(q, v) w is the Christoffel form: symmetric in v and w, and C(q, v) v is the bias term
    q = random_joint_vectors(1, seed=14)[0]
    v, w = rng.normal(size=(2, 6)) * 0.1
    assert np.allclose(model.terms(q, v, w)[1], model.terms(q, w, v)[1], atol=1e-9)


@pytest.mark.parametrize("variant", ["printed", "continuous"])
@pytest.mark.parametrize("literal", [False, True])
def test_scalar_laws_equal_the_vectorised_formulas(variant, literal):
    p = dataclasses.replace(rl.ReachingLawParams(), nfal_variant=variant, literal_k2=literal)
    s = np.concatenate([np.linspace(-2, 2, 401), [0.01, -0.01, 1e-9, -1e-9, 0.0]])
    got = np.concatenate([rl.make_reaching_law("ipsmc", p)(s[i:i + 6]) for i in range(0, len(s), 6)])
    want = rl.ipsmc(s, p.eps, p.alpha1, p.alpha2, p.mu, p.phi, p.k1, p.beta1, p.k2, p.beta2, literal, variant)
    assert np.allclose(got, want, rtol=1e-14, atol=1e-300)
    assert np.allclose(rl.make_reaching_law("power", p)(s), rl.power(s, p.eps, p.power_alpha), rtol=1e-14)
    assert np.array_equal(rl.make_reaching_law("sign", p)(s), rl.sign(s, p.eps))
