"""Forward and inverse kinematics, Jacobians (paper section 2.1; ERRATA K, I, J)."""
import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable

from conftest import corner_joint_vectors, random_joint_vectors
from heavyarm.systems import kinematics as kin
from heavyarm.systems.kinematics import (FRAMES, Q_HOME, Q_LOWER, Q_UPPER, UnreachablePoseError, coupled_jacobian,
                                coupled_jacobian_pinv, forward_kinematics, forward_kinematics_dh,
                                geometric_jacobian, inverse_kinematics, jacobian_dot_times_v)

SAMPLES = np.vstack([Q_HOME, corner_joint_vectors(), random_joint_vectors(1000, seed=1)])


def drake_pose(plant, ctx, q, frame):
    plant.SetPositions(ctx, q)
    return plant.GetFrameByName(frame).CalcPoseInWorld(ctx).GetAsMatrix4()


def test_home_pose_matches_errata_k3():
    assert np.allclose(forward_kinematics(Q_HOME)[:3, 3], [2.265, 10.58485, 0.0], atol=1e-12)
    assert np.allclose(forward_kinematics(Q_HOME, "tool")[:3, 3], [2.265, 11.89285, 0.0], atol=1e-12)


@pytest.mark.parametrize("frame", FRAMES)
def test_dh_chain_equals_closed_form_equals_drake(model_plant, frame):
    plant, ctx = model_plant
    worst_dh = worst_drake = 0.0
    for q in SAMPLES:
        closed = forward_kinematics(q, frame)
        worst_dh = max(worst_dh, np.abs(forward_kinematics_dh(q, frame) - closed).max())
        worst_drake = max(worst_drake, np.abs(drake_pose(plant, ctx, q, frame) - closed).max())
    assert worst_dh < 1e-9 and worst_drake < 1e-9


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("split", ["equal", "proportional"])
def test_ik_round_trip(frame, split):
    worst = 0.0
    for q in random_joint_vectors(1000, seed=2):
        q45 = q[3] + q[4]
        lo = kin.Q45_HOME
        hi = lo + (2 * min(Q_UPPER[3] - Q_HOME[3], Q_UPPER[4] - Q_HOME[4]) if split == "equal"
                   else (Q_UPPER[3] - Q_LOWER[3]) + (Q_UPPER[4] - Q_LOWER[4]))
        q45 = lo + (q45 - Q_LOWER[3] - Q_LOWER[4]) / (Q_UPPER[3] + Q_UPPER[4] - lo) * (hi - lo)
        q[3], q[4] = kin.split_telescope(q45, split)
        got = inverse_kinematics(forward_kinematics(q, frame), frame, split)
        worst = max(worst, np.abs(got - q).max())
    assert worst < 1e-9


def test_ik_rejects_nonzero_ax():
    T = forward_kinematics(Q_HOME)
    R = T[:3, :3] @ np.array([[1, 0, 0], [0, np.cos(0.05), -np.sin(0.05)], [0, np.sin(0.05), np.cos(0.05)]])
    T[:3, :3] = R
    assert abs(T[0, 2]) > 1e-3
    with pytest.raises(UnreachablePoseError, match="a_x"):
        inverse_kinematics(T)


def test_ik_rejects_pose_beyond_stroke():
    # The paper's q_end: q45 = 21.1 m needs q5 = 15.4224 m under the equal split (ERRATA I3).
    q_end = np.array([0.0, np.pi, -np.pi / 2, 7.0, 14.1, -np.pi / 2])
    with pytest.raises(UnreachablePoseError, match="q5_telescope2"):
        inverse_kinematics(forward_kinematics(q_end))
    far = forward_kinematics(Q_HOME)
    far[1, 3] += 30.0
    with pytest.raises(UnreachablePoseError):
        inverse_kinematics(far)


def test_unreachable_pose_error_is_value_error():
    assert issubclass(UnreachablePoseError, ValueError)


def fd_position_jacobian(q, frame, h=1e-6):
    J = np.zeros((3, 6))
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        J[:, k] = (forward_kinematics(q + dq, frame)[:3, 3] - forward_kinematics(q - dq, frame)[:3, 3]) / (2 * h)
    return J


def fd_angular_jacobian(q, frame, h=1e-6):
    """omega from the skew part of dR R^T, by central differences."""
    J = np.zeros((3, 6))
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        dR = (forward_kinematics(q + dq, frame)[:3, :3] - forward_kinematics(q - dq, frame)[:3, :3]) / (2 * h)
        W = dR @ forward_kinematics(q, frame)[:3, :3].T
        J[:, k] = (W[2, 1], W[0, 2], W[1, 0])
    return J


@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_matches_drake_and_finite_differences(model_plant, frame):
    plant, ctx = model_plant
    F = plant.GetFrameByName(frame)
    W = plant.world_frame()
    for q in random_joint_vectors(50, seed=3):
        plant.SetPositions(ctx, q)
        Jd = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, F, np.zeros(3), W, W)
        J = geometric_jacobian(q, frame)
        assert np.allclose(J, np.vstack([Jd[3:], Jd[:3]]), atol=1e-9)
        assert np.allclose(J[:3], fd_position_jacobian(q, frame), atol=1e-6)
        assert np.allclose(J[3:], fd_angular_jacobian(q, frame), atol=1e-6)


@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_dot_times_v_matches_drake(model_plant, frame):
    plant, ctx = model_plant
    F = plant.GetFrameByName(frame)
    W = plant.world_frame()
    rng = np.random.default_rng(4)
    for q in random_joint_vectors(50, seed=5):
        v = rng.normal(size=6) * [0.1, 0.05, 0.05, 0.5, 0.5, 0.05]
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        A = plant.CalcBiasSpatialAcceleration(ctx, JacobianWrtVariable.kV, F, np.zeros(3), W, W)
        ours = jacobian_dot_times_v(q, v, frame)
        assert np.allclose(ours[:3], A.translational(), atol=1e-9)
        assert np.allclose(ours[3:], A.rotational(), atol=1e-9)


def test_jacobian_rank_five_and_identical_telescope_columns():
    for q in random_joint_vectors(200, seed=6):
        J = geometric_jacobian(q)
        assert np.array_equal(J[:, 3], J[:, 4])
        sv = np.linalg.svd(J, compute_uv=False)
        assert sv[4] > 1e-3 * sv[0] and sv[5] < 1e-12 * sv[0]
    sv_home = np.linalg.svd(geometric_jacobian(Q_HOME), compute_uv=False)
    assert np.allclose(sv_home, [10.68, 10.63, 1.414, 0.996, 0.0936, 0.0], atol=6e-3)   # ERRATA J1


def test_coupled_jacobian_full_column_rank_and_pinv():
    for q in np.vstack([corner_joint_vectors(), random_joint_vectors(500, seed=8)]):
        for frame in FRAMES:
            Jr = coupled_jacobian(q, frame)
            assert np.linalg.matrix_rank(Jr, tol=1e-6 * np.linalg.norm(Jr, 2)) == 5
            P = coupled_jacobian_pinv(q, frame)
            assert np.allclose(P @ Jr, np.eye(5), atol=1e-10)
    # A feasible twist round-trips (ERRATA J2).
    q = random_joint_vectors(1, seed=9)[0]
    qd = np.array([0.01, 0.002, -0.003, 0.05, 0.05, 0.001])
    twist = geometric_jacobian(q) @ qd
    assert np.allclose(kin.joint_velocity_from_twist(q, twist), qd, atol=1e-11)


def test_task_jacobian_and_its_derivative():
    h = 1e-6
    rng = np.random.default_rng(10)
    for q in random_joint_vectors(30, seed=11):
        J = kin.task_jacobian(q)
        assert abs(np.linalg.det(J)) > 1.0
        Jfd = np.column_stack([(kin.task_coordinates(q + h * e) - kin.task_coordinates(q - h * e)) / (2 * h)
                               for e in np.eye(6)])
        assert np.allclose(J, Jfd, atol=1e-6)
        v, w = rng.normal(size=6) * 0.1, rng.normal(size=6) * 0.1
        dJ = (kin.task_jacobian(q + h * v) - kin.task_jacobian(q - h * v)) / (2 * h)
        assert np.allclose(kin.task_hessian_bilinear(q, v, w), dJ @ w, atol=1e-7)
