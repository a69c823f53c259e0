"""Eq. (24) and eq. (26) in task space, against matrices assembled independently (issue 11, item 7a).

D, C and G come from Drake's mass matrix, bias term and gravity (ArmModel.terms, not the
inverse-dynamics path the controller uses); J_y from systems.kinematics; Jdot_y by central
differences of J_y along qdot (not the controller's analytic bilinear form).  Each assertion names
the plausible mistake it catches.
"""
import numpy as np
import pytest

from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems import kinematics as kin
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.force import PAPER_TASK_S, R3_TASK_S, hybrid_task_force
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law
from heavyarm.systems.sliding_mode import scaled_reaching_law, task_space_law, unit_scales

RNG = np.random.default_rng(11)


@pytest.fixture(scope="module")
def model():
    return ArmModel(make_model_plant())


def eq10_matrices(model, q, v, h=1e-6):
    """D_y, C_y, G_y of eq. (10) with J+ = J_y^-1, and J_y, from explicit matrices."""
    D, _, G = model.terms(q, v, np.zeros(6))
    C = np.column_stack([model.terms(q, v, e)[1] for e in np.eye(6)])   # C(q, v) as a matrix
    J = kin.task_jacobian(q)
    Jdot = (kin.task_jacobian(q + h * v) - kin.task_jacobian(q - h * v)) / (2 * h)
    Ji = np.linalg.inv(J)
    D_y = Ji.T @ D @ Ji
    C_y = Ji.T @ (C - D @ Ji @ Jdot) @ Ji
    G_y = Ji.T @ G
    return D_y, C_y, G_y, J


def random_case():
    q = kin.Q_HOME + RNG.uniform([0.05, -0.05, -0.1, 0.5, 0.5, -0.02], [0.6, 0.05, 0.1, 6.0, 3.5, 0.02])
    v = RNG.uniform(-1, 1, 6) * np.array([0.2, 0.05, 0.1, 1.0, 1.0, 0.2])
    y, J = kin.task_kinematics(q)
    # a desired state away from the actual one, so that e, e_dot, s and qdot_r - qdot are all nonzero
    y_d = y + RNG.uniform(-1, 1, 6) * np.array([0.05, 0.05, 0.05, 0.01, 0.01, 0.02])
    ydot_d = J @ v + RNG.uniform(-1, 1, 6) * np.array([0.1, 0.1, 0.1, 0.02, 0.02, 0.05])
    yddot_d = RNG.uniform(-1, 1, 6) * np.array([0.5, 0.5, 0.5, 0.05, 0.05, 0.2])
    return q, v, y_d, ydot_d, yddot_d


def eq24(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale):
    """F_p of eq. (24) assembled from eq. (10)'s matrices, and the parts of it."""
    D_y, C_y, G_y, J = eq10_matrices(model, q, v)
    y = kin.task_coordinates(q)
    e, e_dot = y_d - y, ydot_d - J @ v
    s = e_dot + Lambda * e
    delta_dot, delta_ddot = ydot_d + Lambda * e, yddot_d + Lambda * e_dot
    W = D_y if scale == "inertia" else np.eye(6)
    return D_y @ delta_ddot + C_y @ delta_dot + G_y, W @ rho(s), s, D_y, J


@pytest.mark.parametrize("scale", ["force", "inertia"])
@pytest.mark.parametrize("units", ["si", "mm"])
def test_task_space_law_equals_eq24_from_explicit_eq10_matrices(model, scale, units):
    """Catches: Jdot dropped from qddot_r; C(q, qdot) qdot in place of C(q, qdot) qdot_r; Lambda
    with the wrong sign in delta_dot or delta_ddot; gravity with the wrong sign in the model torque;
    the reaching term with the wrong sign or the wrong weight W; the unit boundary applied twice or
    not at all."""
    Lambda = np.array([3.0, 4.0, 5.0, 2.0, 6.0, 7.0])      # distinct per axis: an index mix-up shows
    rho = scaled_reaching_law(make_reaching_law("ipsmc", ReachingLawParams()), units, scale)
    for _ in range(5):
        q, v, y_d, ydot_d, yddot_d = random_case()
        F_model, F_reach, s_ref, _, J = eq24(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale)
        tau, s, J_law = task_space_law(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale)
        F_p = np.linalg.solve(J.T, tau)
        assert np.allclose(s, s_ref, rtol=1e-12, atol=1e-12)
        assert np.allclose(J_law, J, atol=1e-12)
        scale_F = np.abs(F_model).max()
        assert np.abs(F_p - (F_model + F_reach)).max() < 1e-7 * scale_F
        # the reaching term is visible at this tolerance (else the sign test above proves nothing)
        assert np.abs(F_reach).max() > 30 * 1e-7 * scale_F


def test_each_term_of_eq24_is_visible_in_the_comparison(model):
    """The test above would not catch a dropped term that is below its tolerance: show that at these
    states Jdot qdot_r, C (qdot_r - qdot), Lambda e and G each move F_p far above it."""
    Lambda = np.full(6, 5.0)
    rho = make_reaching_law("ipsmc", ReachingLawParams())
    q, v, y_d, ydot_d, yddot_d = random_case()
    D_y, C_y, G_y, J = eq10_matrices(model, q, v)
    F_model, _, _, _, _ = eq24(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, "force")
    tol = 1e-7 * np.abs(F_model).max()
    y = kin.task_coordinates(q)
    e = y_d - y
    Ji = np.linalg.inv(J)
    D, _, G = model.terms(q, v, np.zeros(6))
    Jdot = (kin.task_jacobian(q + 1e-6 * v) - kin.task_jacobian(q - 1e-6 * v)) / 2e-6
    qdot_r = Ji @ (ydot_d + Lambda * e)
    assert np.abs(Ji.T @ D @ Ji @ Jdot @ qdot_r).max() > 100 * tol             # the Jdot term
    C_diff = model.terms(q, v, qdot_r - v)[1]
    assert np.abs(Ji.T @ C_diff).max() > 100 * tol                            # C qdot_r vs C qdot
    assert np.abs(D_y @ (Lambda * e) + C_y @ (Lambda * e)).max() > 100 * tol   # Lambda e
    assert np.abs(Ji.T @ G).max() > 100 * tol                                  # G


def test_hybrid_task_force_selects_feedback_and_force_loop():
    """Catches S and I - S swapped in the mixer, and the force reference F_d added on top of the
    model's payload (double counting)."""
    S = np.array(PAPER_TASK_S)
    F_model = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    F_reach = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    F_f, F_d = np.array([7.0, 8.0, 4100.0]), np.array([5.0, 6.0, 4000.0])
    # position axes x, y, sigma: model + reaching; force axes z, theta_x, theta_a: model + (F_f - F_d)
    assert np.allclose(hybrid_task_force(F_model, F_reach, F_f, F_d, S, "task"),
                       [11.0, 22.0, 3.0 + 100.0, 4.0, 5.0, 66.0])
    assert np.allclose(hybrid_task_force(F_model, F_reach, F_f, F_d, np.array(R3_TASK_S), "task"),
                       [11.0, 22.0, 3.0 + 100.0, 44.0, 5.0, 66.0])
    assert np.allclose(hybrid_task_force(F_model, F_reach, F_f, F_d, S, "task_additive"),
                       [11.0, 22.0, 33.0 + 100.0, 44.0, 55.0, 66.0])
    with pytest.raises(ValueError):
        hybrid_task_force(F_model, F_reach, F_f, F_d, S, "joint")


@pytest.mark.parametrize("S", [PAPER_TASK_S, R3_TASK_S])
@pytest.mark.parametrize("scale", ["force", "inertia"])
@pytest.mark.parametrize("mixing", ["task", "task_additive"])
def test_task_space_law_with_selection_equals_eq26_assembled(model, scale, mixing, S):
    """The controller's one-update eq. (26) equals hybrid_task_force on eq. (10)'s matrices.
    Catches: S applied where I - S belongs (or the reverse) inside the controller; the Lambda terms
    left on the force axes in ``task`` mode; the force feedback mapped through the wrong Jacobian
    rows; with W = D_y, the selection applied after D_y instead of before."""
    Lambda = np.array([3.0, 4.0, 5.0, 2.0, 6.0, 7.0])
    S = np.array(S)
    rho = make_reaching_law("ipsmc", ReachingLawParams())
    for _ in range(3):
        q, v, y_d, ydot_d, yddot_d = random_case()
        D_y, C_y, G_y, J = eq10_matrices(model, q, v)
        y = kin.task_coordinates(q)
        e, e_dot = y_d - y, ydot_d - J @ v
        s = e_dot + Lambda * e
        Lm = S * Lambda if mixing == "task" else Lambda
        F_model = D_y @ (yddot_d + Lm * e_dot) + C_y @ (ydot_d + Lm * e) + G_y
        r = rho(s)
        if scale == "inertia":    # acceleration-level selection: D_y S rho
            F_reach = D_y @ (S * r if mixing == "task" else r)
            expected = hybrid_task_force(F_model, F_reach, [3.0, -2.0, 150.0], [1.0, 1.0, 100.0], S, "task_additive")
        else:
            expected = hybrid_task_force(F_model, r, [3.0, -2.0, 150.0], [1.0, 1.0, 100.0], S, mixing)
        dF = np.array([2.0, -3.0, 50.0])
        tau, _, _ = task_space_law(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale, S=S, dF=dF, mixing=mixing)
        F = np.linalg.solve(J.T, tau)
        assert np.abs(F - expected).max() < 1e-7 * np.abs(F_model).max()


def test_exact_model_at_rest_needs_no_force_feedback(model):
    """At rest on the plan with the exact model and F_e = F_d, the hybrid command is the static
    holding torque -tau_g (arm + payload): nothing is counted twice along z.  Catches the
    feedforward F_d added on top of G_y (+4 kN along z) and gravity with the wrong sign."""
    q = kin.Q_HOME + np.array([0.2, 0.0, 0.0, 1.0, 1.0, 0.0])
    y = kin.task_coordinates(q)
    rho = make_reaching_law("ipsmc", ReachingLawParams())
    tau, s, J = task_space_law(model, q, np.zeros(6), y, np.zeros(6), np.zeros(6), np.full(6, 1e-4), rho,
                               S=np.array(PAPER_TASK_S), dF=np.zeros(3))
    plant = model.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    hold = -plant.CalcGravityGeneralizedForces(ctx)
    assert np.allclose(s, 0.0, atol=1e-12)
    assert np.allclose(tau, hold, rtol=1e-9, atol=1e-6)
    assert hold[0] > 9e4       # the lift holds the arm and its payload: > 90 kN (a sign flip shows)


def test_unit_boundary_mm():
    """The paper's N-mm-s reading: s in mm/s into the law, N (translational) and N mm -> N m
    (rotational) out; with W = D_y an acceleration in mm/s^2 -> m/s^2.  Checked against the law
    evaluated by hand at s = 1 mm/s on a translational axis (nfal's linear branch: 1 < mu? no: mu =
    0.01 mm/s, so the outer branch |s|^0.5 tanh(s / phi))."""
    p = ReachingLawParams()
    U, V = unit_scales("mm", "force")
    assert np.allclose(U, [1e3, 1e3, 1e3, 1, 1, 1e3]) and np.allclose(V, [1, 1, 1, 1e-3, 1e-3, 1])
    U, V = unit_scales("mm", "inertia")
    assert np.allclose(U * V, 1.0)
    rho = scaled_reaching_law(make_reaching_law("ipsmc", p), "mm", "force")
    s = np.array([1e-3, 0, 0, 1e-3, 0, 0])        # 1 mm/s, and 1 mrad/s
    by_hand_mm = p.eps * 1.0 ** 0.5 * np.tanh(1.0 / p.phi) + p.k1 * 1.0 + p.k2 * 1.0      # N
    inner = p.eps * 1e-3 * p.mu ** (p.alpha1 - 1.0)                                        # 1e-3 < mu = 0.01
    by_hand_rad = (inner + p.k1 * 1e-9 + p.k2 * 1e-6) * 1e-3                               # N mm -> N m
    out = rho(s)
    assert out[0] == pytest.approx(by_hand_mm, rel=1e-12)
    assert out[3] == pytest.approx(by_hand_rad, rel=1e-12)
    assert out[1] == 0.0


def test_force_axes_are_the_task_image_of_the_paper_force_joints():
    """The derivation behind PAPER_TASK_S, over the joint ranges: the lift's column of J_y is e_z
    exactly; the luff's lies in span(e_z, e_theta_x); a unit theta_a with everything else held is
    made mostly by the wrist; x, y and sigma are made by the position joints (slew and telescopes)
    plus, for x, a wrist counter-rotation that keeps theta_a."""
    S = np.array(PAPER_TASK_S)
    assert list(np.flatnonzero(S == 0)) == [2, 3, 4]    # z, theta_x and theta_a
    assert list(np.flatnonzero(np.array(R3_TASK_S) == 0)) == [2, 4]
    Ji = np.linalg.inv(kin.task_jacobian(kin.Q_HOME))
    assert np.allclose(Ji[[0, 1, 5], 1], 0.0, atol=1e-12)      # at home a unit y moves no force joint
    l = kin.Q45_HOME + kin.A6
    assert Ji[5, 4] == pytest.approx(l / kin.Q45_HOME, rel=1e-9)  # the wrist makes 1.12 of a unit yaw
    for _ in range(50):
        q = RNG.uniform(kin.Q_LOWER, kin.Q_UPPER)
        J = kin.task_jacobian(q)
        assert np.allclose(J[:, 0], [0, 0, 1, 0, 0, 0])
        assert np.allclose(J[[0, 4, 5], 1], 0.0, atol=1e-12)
        Ji = np.linalg.inv(J)
        yaw = Ji[:, 4]                                   # joint motion of a unit theta_a
        assert abs(yaw[5]) > 0.9 and abs(yaw[5]) > 8 * abs(yaw[2])
        # a unit y is the telescope's: the lift and wrist only correct for the luff's tilt (tan 5 deg at |q2 - pi| = 5 deg)
        assert abs(Ji[3, 1] + Ji[4, 1]) > 0.95 and np.abs(Ji[[0, 1, 5], 1]).max() <= 1.001 * np.tan(np.radians(5.0))
        assert np.allclose(Ji[[0, 1, 2, 5], 5], 0.0, atol=1e-12)  # sigma only splits the telescope


def test_controller_computes_eq26_in_its_update(model):
    """The LeafSystem in task mode: ports F_f and F_d, the held order (tau, s, F_p), and its tau equal
    to task_space_law with dF = F_f - F_d and the unit boundary.  Catches F_d - F_f (the force
    feedback with the wrong sign), the ports crossed, and the held vector in another order than
    ``held_names`` says (the recipe demultiplexes it by that order)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource

    from heavyarm.systems.sliding_mode import SlidingModeController
    q, v, y_d, ydot_d, yddot_d = random_case()
    F_f, F_d = np.array([3.0, -2.0, 4150.0]), np.array([1.0, 1.0, 4000.0])
    Lambda = 2.0
    b = DiagramBuilder()
    smc = b.AddSystem(SlidingModeController(model, "ipsmc", ReachingLawParams(), Lambda, 1e-3, "force", units="mm",
                                            mixing="task"))
    assert smc.held_names == ("tau", "s", "F_p")
    for name, value in (("x_d", y_d), ("xdot_d", ydot_d), ("xddot_d", yddot_d), ("state", np.r_[q, v]),
                        ("F_f", F_f), ("F_d", F_d)):
        b.Connect(b.AddSystem(ConstantVectorSource(value)).get_output_port(), smc.GetInputPort(name))
    sim = Simulator(b.Build())
    sim.Initialize()
    ctx = smc.GetMyContextFromRoot(sim.get_context())
    held = smc.GetOutputPort("held").Eval(ctx)
    rho = scaled_reaching_law(make_reaching_law("ipsmc", ReachingLawParams()), "mm", "force")
    tau, s, J = task_space_law(model, q, v, y_d, ydot_d, yddot_d, np.full(6, Lambda), rho, "force",
                               S=np.array(PAPER_TASK_S), dF=F_f - F_d, mixing="task")
    assert np.allclose(held[:6], tau, rtol=1e-12, atol=1e-9)
    assert np.allclose(held[6:12], s, rtol=1e-12, atol=1e-15)
    assert np.allclose(held[12:18], np.linalg.solve(J.T, tau), rtol=1e-9, atol=1e-6)
    assert np.allclose(smc.GetOutputPort("tau").Eval(ctx), held[:6])
    # the force feedback really enters: 150 N along z changes the command by J_z^T 150
    tau0, _, _ = task_space_law(model, q, v, y_d, ydot_d, yddot_d, np.full(6, Lambda), rho, "force",
                                S=np.array(PAPER_TASK_S), dF=np.zeros(3), mixing="task")
    assert np.allclose(held[:6] - tau0, J[2] * 150.0, rtol=1e-9, atol=1e-6)
