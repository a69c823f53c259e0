"""Each control system in the smallest diagram that shows it."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, Sine

from heavyarm.systems.disturbances import DisturbanceParams, DisturbanceSource, JointFriction, disturbance
from heavyarm.systems.force import ForceController, SelectionMixer, force_law, selection_mix
from heavyarm.systems.impedance import ImpedanceFilter, impedance_step_response, impedance_transfer
from heavyarm.systems.kinematics import Q_HOME, geometric_jacobian

M, B, K = 1.0, 100.0, 400.0
DT = 1e-3


def impedance_diagram(F_I_source):
    b = DiagramBuilder()
    imp = b.AddSystem(ImpedanceFilter(M, B, K, DT))
    zero = b.AddSystem(ConstantVectorSource(np.zeros(6)))
    for name in ("x_r", "xdot_r", "xddot_r"):
        b.Connect(zero.get_output_port(), imp.GetInputPort(name))
    b.Connect(F_I_source(b), imp.GetInputPort("F_I"))
    b.Connect(b.AddSystem(ConstantVectorSource(np.zeros(3))).get_output_port(), imp.GetInputPort("F_e"))
    log = LogVectorOutput(imp.GetOutputPort("offset"), b, DT)
    return b.Build(), log


def test_impedance_step_matches_analytic_solution():
    E_f = np.array([10.0, -4.0, 250.0])
    d, log = impedance_diagram(lambda b: b.AddSystem(ConstantVectorSource(E_f)).get_output_port())
    sim = Simulator(d)
    sim.AdvanceTo(5.0)
    data = log.FindLog(sim.get_context())
    t, e = data.sample_times(), data.data()
    for i in range(3):
        # the filter holds E_f over each step, so its state at t_k answers the input applied from t = 0
        exact = impedance_step_response(t, E_f[i], M, B, K)
        assert np.allclose(e[i], exact, rtol=1e-6, atol=1e-9 * abs(E_f[i] / K))
        assert e[i, -1] == pytest.approx(E_f[i] / K, rel=1e-6)


@pytest.mark.parametrize("omega", [1.0, 5.0, 20.0])
def test_impedance_frequency_response_matches_eq13(omega):
    amp = 100.0
    d, log = impedance_diagram(lambda b: b.AddSystem(Sine(np.full(3, amp), np.full(3, omega), np.zeros(3))).get_output_port(0))
    sim = Simulator(d)
    T = 4.0 + 6 * 2 * np.pi / omega
    sim.AdvanceTo(T)
    data = log.FindLog(sim.get_context())
    t, e = data.sample_times(), data.data()[0]
    keep = t > 4.0
    # the input held over [t_k, t_k+1) is amp sin(omega t_k); the filter state at t_k+1 responds to it,
    # which is the continuous response to a half-step-delayed sine: compare with H(j omega) e^{-j omega dt/2}.
    A = np.column_stack([np.sin(omega * t[keep]), np.cos(omega * t[keep])])
    c = np.linalg.lstsq(A, e[keep], rcond=None)[0]
    measured = (c[0] + 1j * c[1]) / amp
    expected = impedance_transfer(1j * omega, M, B, K) * np.exp(-1j * omega * DT / 2)
    assert abs(measured - expected) < 2e-3 * abs(expected)


def test_force_law_and_mixer_on_known_inputs():
    F = force_law(np.array([0, 0, 4000.0]), np.array([10.0, 0, 3900.0]), 0.5)
    assert np.allclose(F, [-5.0, 0.0, 4050.0])
    tp, tf = np.arange(1.0, 7.0), 10 * np.arange(1.0, 7.0)
    S = np.array([0, 0, 1, 1, 1, 0.0])
    assert np.allclose(selection_mix(tp, tf, S, "literal"), [10, 20, 3, 4, 5, 60])
    assert np.allclose(selection_mix(tp, tf, S, "additive"), [11, 22, 3, 4, 5, 66])


def test_mixer_and_force_controller_systems_clip_and_report():
    limits = np.array([100.0, 100, 100, 100, 100, 100])
    b = DiagramBuilder()
    fc = b.AddSystem(ForceController(0.5))
    mixer = b.AddSystem(SelectionMixer(limits, mode="literal"))
    b.Connect(b.AddSystem(ConstantVectorSource([0, 0, 4000.0])).get_output_port(), fc.GetInputPort("F_d"))
    b.Connect(b.AddSystem(ConstantVectorSource([0, 0, 3800.0])).get_output_port(), fc.GetInputPort("F_e"))
    b.Connect(b.AddSystem(ConstantVectorSource(np.concatenate([Q_HOME, np.zeros(6)]))).get_output_port(),
              fc.GetInputPort("state"))
    b.Connect(b.AddSystem(ConstantVectorSource([50.0, -50, 150, -150, 99, 0])).get_output_port(),
              mixer.GetInputPort("tau_p"))
    b.Connect(fc.GetOutputPort("tau_f"), mixer.GetInputPort("tau_f"))
    d = b.Build()
    sim = Simulator(d)
    sim.Initialize()            # the force controller is periodic: its initialization event fills it
    ctx = sim.get_context()
    F_f = fc.GetOutputPort("F_f").Eval(fc.GetMyContextFromRoot(ctx))
    assert np.allclose(F_f, [0, 0, 4100.0])
    tau_f = geometric_jacobian(Q_HOME, "tool")[:3].T @ F_f
    mc = mixer.GetMyContextFromRoot(ctx)
    tau = mixer.GetOutputPort("tau").Eval(mc)
    expected = np.clip([tau_f[0], tau_f[1], 150, -150, 99, tau_f[5]], -100, 100)
    assert np.allclose(tau, expected)
    sat = mixer.GetOutputPort("saturated").Eval(mc)
    assert np.array_equal(sat, (np.abs([tau_f[0], tau_f[1], 150, -150, 99, tau_f[5]]) > 100).astype(float))
    assert sat[2] == sat[3] == 1 and sat[4] == 0


def test_disturbance_terms_against_formula():
    q = Q_HOME.copy()
    qd = np.array([0.1, -0.02, 0.0, 0.5, -0.3, 0.01])
    t = 0.3
    base = DisturbanceParams(sign_gain=0, viscous_gain=0, periodic_amplitude=0)
    only = lambda **kw: DisturbanceParams(**{**base.__dict__, **kw})  # noqa: E731
    assert np.allclose(disturbance(t, q, qd, only(sign_gain=10.0)), 10 * np.sign(qd))
    assert np.allclose(disturbance(t, q, qd, only(viscous_gain=8.0)), 8 * qd)
    per = 20 * np.array([np.sin(np.pi * t), np.cos(np.pi * t), np.sin(np.pi * t)])
    assert np.allclose(disturbance(t, q, qd, only(periodic_amplitude=20.0)), np.r_[per, 0, 0, 0])
    cart = disturbance(t, q, qd, only(periodic_amplitude=20.0, periodic_where="cartesian"))
    assert np.allclose(cart, geometric_jacobian(q, "tool")[:3].T @ per)
    assert np.allclose(disturbance(t, q, qd, only(sign_gain=10.0, scale=0.5)), 5 * np.sign(qd))
    assert np.allclose(disturbance(t, q, qd, DisturbanceParams(enabled=False)), 0)
    full = disturbance(t, q, qd, DisturbanceParams())
    assert np.allclose(full, 10 * np.sign(qd) + 8 * qd + np.r_[per, 0, 0, 0])
    # the systems output the applied force -f, seeded noise is reproducible
    src = DisturbanceSource(DisturbanceParams(noise_std=1.0), seed=3, horizon=1.0)
    src2 = DisturbanceSource(DisturbanceParams(noise_std=1.0), seed=3, horizon=1.0)
    outs = []
    for s in (src, src2):
        ctx = s.CreateDefaultContext()
        ctx.SetTime(t)
        s.get_input_port().FixValue(ctx, np.concatenate([q, qd]))
        outs.append(s.get_output_port().Eval(ctx))
    assert np.array_equal(outs[0], outs[1])
    assert np.linalg.norm(outs[0] + full) > 0.1
    fr = JointFriction(0.1, 0.5, 1e-3)
    ctx = fr.CreateDefaultContext()
    fr.get_input_port().FixValue(ctx, np.concatenate([q, qd]))
    assert np.allclose(fr.get_output_port().Eval(ctx), -(0.1 * qd + 0.5 * np.tanh(qd / 1e-3)))
