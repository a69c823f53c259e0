"""Sliding-mode position controller in task space (paper eqs. 14-24; ERRATA J1-J4, S1-S4).

Task space (the closing note of the control-systems issue writes this out)
-------------------------------------------------------------------------
y = [p (tool point, 3), theta_x = q2, theta_a = q3 + q6, sigma = dq4 - dq5]  (``task_coordinates``).
The first five are the arm's five pose coordinates; sigma is the telescope split, which no pose
observes.  J_y = dy/dq is square and invertible in the joint ranges, so eq. (10) is well posed with
J+ = J_y^-1 and nothing singular is inverted; D_y = J_y^-T D J_y^-1 is positive definite.

    e = y_d - y                               (14)
    delta_dot = ydot_d + Lambda e             (15)
    s = delta_dot - ydot = e_dot + Lambda e   (17)
    delta_ddot = yddot_d + Lambda e_dot
    F_p = D_y delta_ddot + C_y delta_dot + G_y + W rho(s)           (24)

with D_y, C_y, G_y of eq. (10).  Evaluated in joint space, exactly:
    qdot_r = J_y^-1 delta_dot,   qddot_r = J_y^-1 (delta_ddot - Jdot_y(q, qdot) qdot_r)
    tau_p = J_y^T F_p = D qddot_r + C(q, qdot) qdot_r + G + J_y^T W rho(s)
(systems.dynamics.ArmModel.joint_forces evaluates D a + C(q, v) w + G with two Drake calls).
``reaching_scale``: "force" uses W = I (eq. 24 as printed: rho is a force, the paper's eps = 35 N);
"inertia" uses W = D_y, so that the closed loop is ds/dt = -rho(s) on every axis, unit-consistent
with the scalar reaching study of ERRATA section S.  Everything else is identical between laws.

Units of the reaching law (ERRATA R1, docs/readings.md section 2)
------------------------------------------------------------------
``units`` says in which unit system the paper's numbers (eps, mu, phi, k1, k2) are read.  The
conversion happens at one boundary, around rho, and nowhere else (the logged s stays SI):
    rho_SI(s) = V rho_law(U s)
"si":  U = V = I (the numbers act on s in m/s, rad/s; the term is in N, N m or, scaled by D_y,
       in m/s^2, rad/s^2).
"mm":  the paper's N-mm-s.  U = diag(1e3, 1e3, 1e3, 1, 1, 1e3) turns m/s into mm/s on the
       translational axes (p and the telescope split sigma); angles are the same in both.  With
       W = I the term is a force in N on the translational axes (V = 1) and a moment in N mm on the
       rotational ones (V = 1e-3 to N m); with W = D_y it is an acceleration in mm/s^2 (V = 1e-3)
       and rad/s^2 (V = 1), i.e. V = U^-1.

Selection in task space (eq. 26 read as Raibert-Craig, ERRATA R3; docs/readings.md section 1)
-------------------------------------------------------------------------------------------
With a task selection S_y (1 = position axis) and the force loop's output F_f and reference F_d,
``mixing="task"`` returns the whole joint command in the same update:
    F = D_y delta_ddot_S + C_y delta_dot_S + G_y + S_y W rho(s) + (I - S_y) [F_f - F_d; 0]
    delta_dot_S = ydot_d + S_y Lambda e,  delta_ddot_S = yddot_d + S_y Lambda e_dot
i.e. the model (arm + nominal payload) on every axis, the position feedback (Lambda and rho) on
the position axes only, and on the force axes the force loop's feedback F_f - F_d = K_fp (F_d - F_e):
the feedforward F_d = m (xddot_r + g) is not added again, since G_y and D_y already hold the payload
(systems.force.hybrid_task_force).  With W = D_y the selection acts on the acceleration,
D_y S_y rho, so the position feedback does not accelerate the force axes.  ``task_additive`` keeps
the position feedback on every axis: F = F_p + (I - S_y) [F_f - F_d; 0].
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import compiled as cc
from heavyarm.systems.compiled_loop import hosted_update
from heavyarm.systems import kinematics as kin
from heavyarm.systems.disturbances import joint_friction
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.force import PAPER_TASK_S
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law

SCALES = ("force", "inertia")
UNITS = ("si", "mm")
TASK_MIXING = ("task", "task_additive")
_ZERO3 = np.zeros(3)
_TRANSLATIONAL = np.array([True, True, True, False, False, True])   # p_x, p_y, p_z, sigma [m]


def unit_scales(units: str, scale: str = "force", levers=None):
    """(U, V) of the reaching-law boundary rho_SI(s) = V rho_law(U s) (module docstring, ERRATA R1).

    ``levers`` (2, m): the lever at which the law acts on each rotational axis (theta_x, theta_a): a
    rate s [rad/s] is the tool speed L s, and the law's force at the tool is the moment L rho (W = I),
    or its acceleration the angular acceleration rho / L (W = D_y).  So the paper's numbers mean the
    same on every axis (docs/readings.md section 2.1).  None: one unit length of the system (1 mm in
    "mm", 1 m in "si"), the earlier reading, in which the law's N-mm-s term is a moment in N mm on
    rad/s and gives the rotational axes next to no feedback."""
    if units not in UNITS:
        raise ValueError(f"reaching-law units must be one of {UNITS}, got {units!r}")
    if scale not in SCALES:
        raise ValueError(f"reaching scale must be one of {SCALES}, got {scale!r}")
    length = 1e3 if units == "mm" else 1.0           # the law's length units per metre
    L = np.full(2, 1.0 / length) if levers is None else np.asarray(levers, dtype=float).reshape(2)
    if not np.all(L > 0):
        raise ValueError(f"levers must be two positive lengths in m, got {levers!r}")
    U = np.full(6, length)                          # m/s -> mm/s on p and sigma
    U[3:5] = length * L                             # rad/s -> the tool's speed at the lever
    if scale == "inertia":
        return U, 1.0 / U                           # mm/s^2 -> m/s^2, and the tool's acceleration -> rad/s^2
    V = np.ones(6)
    V[3:5] = L                                      # the law's force at the lever -> a moment in N m
    return U, V


def scaled_reaching_law(rho, units: str = "si", scale: str = "force", levers=None):
    """rho with the unit boundary of ``unit_scales`` folded in (the identity where U = V = 1)."""
    U, V = unit_scales(units, scale, levers)
    if np.all(U == 1.0) and np.all(V == 1.0):
        return rho
    return lambda s: V * rho(U * s)


def sliding_surface(y_d, ydot_d, y, ydot, Lambda):
    """(e, e_dot, s) of eqs. (14), (17)."""
    e = y_d - y
    e_dot = ydot_d - ydot
    return e, e_dot, e_dot + Lambda * e


def task_space_law(model: ArmModel, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale: str = "force",
                   frame: str = "tool", S=None, dF=None, mixing: str = "task"):
    """Eq. (24) for state (q, v).  Returns (tau, s, J_y); F = J_y^-T tau.

    Without ``S`` this is eq. (24): tau_p = J_y^T F_p.  With the task selection ``S`` (6, 1 =
    position axis) it is eq. (26) in task space (module docstring), and ``dF`` (3, N) is the force
    loop's feedback F_f - F_d at the tool point (None: zero).  ``rho`` returns SI (see
    ``scaled_reaching_law``).  Two structured solves with J_y and one inverse-dynamics evaluation.
    """
    y, J = kin.task_kinematics(q, frame)
    e, e_dot, s = sliding_surface(y_d, ydot_d, y, J @ v, Lambda)
    r = rho(s)
    Lm = Lambda
    if S is not None and mixing == "task":
        Lm = S * Lambda
        r = S * r
    delta_dot = ydot_d + Lm * e
    delta_ddot = yddot_d + Lm * e_dot
    qdot_r = kin.solve_task_jacobian(J, delta_dot)
    acc = delta_ddot - kin.task_hessian_bilinear(q, v, qdot_r, frame)
    if scale == "inertia":       # W = D_y: D J^-1 (acc + rho)
        tau = model.joint_forces(q, v, qdot_r, kin.solve_task_jacobian(J, acc + r))
    else:                        # W = I: J^T rho
        tau = model.joint_forces(q, v, qdot_r, kin.solve_task_jacobian(J, acc)) + J.T @ r
    if dF is not None:
        tau += J[:3].T @ ((1.0 - S[:3]) * dF)
    return tau, s, J


class SlidingModeController(LeafSystem):
    """Eqs. (14)-(24) as a periodic discrete controller (zero-order hold, default 1 ms); with
    ``mixing="task"`` or ``"task_additive"`` also eq. (26) in task space, in the same update.

    Inputs:  x_d, xdot_d, xddot_d (6: task coordinates, see the module docstring; m, rad and rates),
             state (12: plant q [m, rad] and v [m/s, rad/s]),
             F_f (3, N, with ``force_input`` or a task mixing: the force loop's end-effector force, eq. 25),
             F_d (3, N, task mixing only: the force reference of eq. 25, world frame)
    Outputs (joint-space, ``mixing=None``): tau_p (6: joint forces J_y^T F_p [N, N m]),
             s (6: [m/s, rad/s]), F_p (6: task force [N, N m], unless ``output_F_p`` is False),
             tau_f (6: J_v^T F_f [N, N m], only with ``force_input``: eq. 26's map of the force loop,
             sharing this update's Jacobian)
    Outputs (task mixing): tau (6: the whole command of eq. 26 in task space, before saturation
             [N, N m]), s (6), F_p (6: J_y^-T tau, unless ``output_F_p`` is False)
    held (all of the above, concatenated in that order, read by Drake without a Python call)
    The outputs are held between updates.  Timing on a discrete MultibodyPlant at the same period
    (measured: tests/test_recipe.py::test_control_timing_the_command_from_a_state_drives_the_next_plant_step):
    in the update at t_n the controller reads the state the plant has just stepped to, and its
    command is the actuation of the plant's next step, so u_n = g(x_n) drives x_n -> x_{n+1} with no
    period of delay (a measurement delay is a separate block: plant.sensors.delay_steps).  An
    initialization event makes the outputs valid at t = 0.

    The update (one Python callback per period) runs ``systems.compiled.update`` (``compiled=True``,
    the default: the same equations as ``task_space_law``, compiled; tests/test_compiled.py holds them
    equal) or ``task_space_law`` itself (``compiled=False``).  ``friction`` = (f_v, f_s, v_s) adds the
    believed friction f_v qdot + f_s tanh(qdot / v_s) to the command in the same update (the recipe
    does so when this output is the whole command); ``host_force_sensor`` folds the wrist force sensor
    and its filter into it too, and ``pack_inputs`` has it read all its inputs from one port.

    ``units``: "si" or "mm" (the paper's N-mm-s for the reaching law; module docstring); ``levers``:
    the rotational axes' levers of ``unit_scales`` (m; None: the earlier unit-length reading).
    ``task_selection``: S_y on y = [p_x, p_y, p_z, theta_x, theta_a, sigma], 1 = position axis
    (default systems.force.PAPER_TASK_S: force control along z, theta_x and theta_a, the task image
    of the paper's force joints 1, 2, 6; systems.force.R3_TASK_S is z and theta_a only).
    ``selection_input``: with a task mixing, S_y is read each update from an input port
    ``task_selection`` (6) instead (the place supervisor switches z to force control at contact).
    """

    def __init__(self, model: ArmModel, law: str = "ipsmc", params: ReachingLawParams | None = None,
                 Lambda=1e-4, period: float = 1e-3, scale: str = "force", frame: str = "tool",
                 output_F_p: bool = True, force_input: bool = False, *, units: str = "si",
                 mixing: str | None = None, task_selection=PAPER_TASK_S, linear_gain: float = 10.0,
                 selection_input: bool = False, compiled: bool = True, friction=None, levers=None):
        super().__init__()
        if scale not in SCALES:
            raise ValueError(f"reaching scale must be one of {SCALES}, got {scale!r}")
        if mixing is not None and mixing not in TASK_MIXING:
            raise ValueError(f"task mixing must be None or one of {TASK_MIXING}, got {mixing!r}")
        self.law = law
        self._model = model
        self._rho = scaled_reaching_law(make_reaching_law(law, params or ReachingLawParams(), linear_gain), units,
                                        scale, levers)
        self._Lambda = np.broadcast_to(np.asarray(Lambda, dtype=float), (6,)).copy()
        self._scale, self._frame = scale, frame
        self._mixing = mixing
        self._S = np.asarray(task_selection, dtype=float).copy() if mixing else None
        if mixing and (self._S.shape != (6,) or not np.all((self._S == 0) | (self._S == 1))):
            raise ValueError(f"task_selection must be six entries of 0 or 1, got {task_selection!r}")
        self._x_d = self.DeclareVectorInputPort("x_d", 6)
        self._xdot_d = self.DeclareVectorInputPort("xdot_d", 6)
        self._xddot_d = self.DeclareVectorInputPort("xddot_d", 6)
        self._state = self.DeclareVectorInputPort("state", 12)
        self._F_f = self.DeclareVectorInputPort("F_f", 3) if (force_input or mixing) else None
        self._F_d = self.DeclareVectorInputPort("F_d", 3) if mixing else None
        # The selection as an input (the place supervisor switches it at contact; issue 13)
        self._S_in = self.DeclareVectorInputPort("task_selection", 6) if (mixing and selection_input) else None
        self._with_F_p = output_F_p
        if mixing:
            names = ["tau", "s"] + (["F_p"] if output_F_p else [])
        else:
            names = ["tau_p", "s"] + (["F_p"] if output_F_p else []) + (["tau_f"] if force_input else [])
        self._held = np.zeros(6 * len(names))
        self.held_names = tuple(names)
        index = self.DeclareDiscreteState(6 * len(names))
        # The same held values as one port computed by Drake itself (no Python call when read).
        self.DeclareStateOutputPort("held", index)
        self._period, self._sensor, self._packed, self._imp = period, None, None, None
        self._friction = None if friction is None else tuple(float(x) for x in friction)
        self._compiled = None
        if compiled:
            p = params or ReachingLawParams()
            inner = (p.mu ** (p.alpha1 - 1.0) if p.nfal_variant == "printed"
                     else p.mu ** (p.alpha2 - 1.0) * np.tanh(p.mu / p.phi))
            U, V = unit_scales(units, scale, levers)
            self._compiled = dict(
                chain=cc.ChainModel(model.plant, kin.JOINT_NAMES), law=law,
                params=[p.eps, p.alpha2, p.mu, p.phi, inner, p.k1, p.beta1, p.k2, p.beta2, float(p.literal_k2),
                        p.power_alpha, linear_gain], U=U, V=V)
            self._constants()
        # The periodic event calls step[0]: this generic update until an initialization has built the
        # compiled path's specialised closure (``_compiled_step``), which reads no attribute of self
        step = self._step = [self._update]
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, lambda context, state: step[0](context, state))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        for i, name in enumerate(names):
            self.DeclareVectorOutputPort(
                name, 6, lambda c, o, i=i: o.SetFromVector(c.get_discrete_state_vector().value()[6 * i:6 * i + 6]),
                prerequisites_of_calc={self.xd_ticket()})

    def _constants(self, S=None):
        """The compiled law's constants (``cc.law_constants``) for the selection ``S`` (None: this
        controller's own, stored as ``_P``; a selection read from the input port is returned only)."""
        c, sensor = self._compiled, self._sensor
        own = S is None
        if own:
            self._P_by_S = {}       # (re)built with the constants: a hosted sensor changes them all
            S = self._S if self._mixing else np.ones(6)
        force = 2 if self._mixing else (1 if self._F_f is not None else 0)
        tau_f_at = 18 if self._with_F_p else 12
        P = cc.law_constants(c["chain"], self._Lambda, c["law"], c["params"], c["U"], c["V"], self._scale,
                             self._frame, S, self._mixing == "task", self._friction or (0.0, 0.0, 1.0),
                             sensor["alpha"] if sensor else 0.0, sensor["at_rest"] if sensor else np.zeros(3),
                             force, tau_f_at if force == 1 else -1)
        if own:
            self._P = P
        return P

    @property
    def compiled(self) -> bool:
        """True when the update runs the compiled law (``systems.compiled.update``)."""
        return self._compiled is not None

    def pack_inputs(self):
        """The sizes of the one input port ``inputs`` that the compiled update then reads instead of the
        named ones: [state (12), x_d, xdot_d, xddot_d (6 each), F_f (3, if declared), F_d (3, if declared)],
        in that order (``parts.add_position_loop`` feeds it with a C++ Multiplexer: one Eval per step);
        hosting the impedance filter, [state (12), x_r, xdot_r, xddot_r (6 each), F_I (3), F_d (3, if
        declared)]."""
        if self._imp is not None:       # the impedance filter's inputs instead (host_impedance)
            if (self._imp[4].shape[0] == 3) != (self._F_f is not None):
                raise ValueError("an update taking F_f and hosting the impedance filter hosts the force loop")
            sizes = [12, 6, 6, 6, 3] + ([3] if self._F_d is not None else [])
        else:
            sizes = [12, 6, 6, 6] + ([3] if self._F_f is not None else []) + ([3] if self._F_d is not None else [])
        self._packed = self.DeclareVectorInputPort("inputs", sum(sizes))
        return sizes

    def host_force_sensor(self, plant, tau_filter: float, noise: bool = False):
        """Folds the wrist force sensor and its first-order filter (``parts.add_force_sensor``) into this
        update (the compiled path only): input ports reaction_forces (the plant's) and, with ``noise``,
        force_noise (3, N); the filtered reading is a second discrete state, starting at the load at
        rest, with the state output port F_e (3, N, world frame).  The reading is
        ``sensors.weld_force_in_world``, filtered as the separate blocks filter it:
        z_{n+1} = (1 - alpha) z_n + alpha (F_n + noise_n), alpha = 1 - exp(-period / tau_filter)."""
        from pydrake.common.value import AbstractValue
        from pydrake.multibody.math import SpatialForce
        from heavyarm.systems.sensors import weld_joint
        if self._compiled is None or not tau_filter > 0:
            raise ValueError("only the compiled update with a filtered sensor hosts the force sensor")
        joint, at_rest = weld_joint(plant)
        self._sensor = dict(joint=joint, at_rest=at_rest, alpha=1.0 - np.exp(-self._period / tau_filter))
        self._reaction = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._noise = self.DeclareVectorInputPort("force_noise", 3) if noise else None
        index = self.DeclareDiscreteState(at_rest)
        self.DeclareStateOutputPort("F_e", index)
        self._constants()

    def host_impedance(self, A, B, C, D):
        """Folds the impedance filter (eqs. 12-13: ``parts.add_impedance``'s discrete LinearSystem (A, B, C,
        D) on [x_r, xdot_r, xddot_r, F_I, F_e]) into this update, after the hosted force sensor, whose
        reading F_e it takes (``compiled_loop.hosted_update``: the same sums as the C++ blocks, bit for
        bit); ``host_force_loop`` adds eq. 25.  Adds a discrete state [w (6, the filter's state, from
        zero), x_d (6), xdot_d (6)] and its state output port ``impedance`` (18), from which the logs
        read x_d and xdot_d: the values this update computed at the last event, the row of the instant
        their state belongs to."""
        if not self.can_host_impedance:
            raise ValueError("only the compiled update hosting the force sensor, with no selection input or "
                             "F_p output and before pack_inputs, hosts the impedance filter")
        self._imp = [np.ascontiguousarray(M, dtype=float) for M in (A, B, C, D)] + [np.zeros((0, 6))]
        self.DeclareStateOutputPort("impedance", self.DeclareDiscreteState(np.zeros(18)))

    def host_force_loop(self, K):
        """Folds the force loop (eq. 25: ``parts.add_force_loop``'s gain ``K``, 3 x 6 on [F_I, F_e]) into
        the update hosting the impedance filter, which then computes F_f itself."""
        if self._imp is None or self._F_f is None:
            raise ValueError("only an update hosting the impedance filter and taking F_f hosts the force loop")
        self._imp[4] = np.ascontiguousarray(K, dtype=float)

    @property
    def hosts_impedance(self) -> bool:
        """True when the impedance filter (and with F_f the force loop) runs in this update."""
        return self._imp is not None

    @property
    def can_host_impedance(self) -> bool:
        """True when ``host_impedance`` may be called: the compiled update hosting the force sensor, with
        no selection input and no F_p output, not yet packed."""
        return self._sensor is not None and self._S_in is None and not self._with_F_p and self._packed is None

    @property
    def constants(self) -> np.ndarray:
        """The compiled update's constants (``cc.law_constants``: the law, its parameters, the chain, the
        hosted sensor's filter), as ``cc.update`` takes them: what another engine's loop calls the same
        update with (docs/mujoco.md)."""
        if self._compiled is None:
            raise ValueError("only the compiled update has constants")
        return self._P

    @property
    def friction(self):
        """(f_v, f_s, v_s) of the friction compensation this update adds, or None."""
        return self._friction

    def at_rest(self) -> np.ndarray:
        """The hosted force sensor's reading of the payload hanging still [N]."""
        return self._sensor["at_rest"].copy()

    def _initialize(self, context, discrete_state):
        self._update(context, discrete_state, initial=True)
        if self._compiled is not None:
            self._step[0] = self._compiled_step()

    def _update(self, context, discrete_state, initial=False):
        if self._compiled is not None:
            return self._update_compiled(context, discrete_state, initial)
        x = self._state.Eval(context)
        q, v = x[:6], x[6:]
        dF, S = None, self._S
        if self._mixing:
            dF = self._F_f.Eval(context) - self._F_d.Eval(context)
            if self._S_in is not None:
                S = self._S_in.Eval(context)
        tau, s, J = task_space_law(self._model, q, v, self._x_d.Eval(context), self._xdot_d.Eval(context),
                                   self._xddot_d.Eval(context), self._Lambda, self._rho, self._scale, self._frame,
                                   S, dF, self._mixing or "task")
        if self._friction is not None:
            tau += joint_friction(v, *self._friction)
        self._hold(context, discrete_state, tau, s, J)

    def _hold(self, context, discrete_state, tau, s, J):
        h = self._held
        h[:6], h[6:12] = tau, s
        k = 12
        if self._with_F_p:
            h[k:k + 6] = np.linalg.solve(J.T, tau)
            k += 6
        if self._F_f is not None and not self._mixing:
            h[k:k + 6] = J[:3].T @ self._F_f.Eval(context)
        discrete_state.get_mutable_vector(0).SetFromVector(h)

    def _compiled_step(self):
        """The compiled update of one period as a closure over this controller's ports and constants
        (``_update_compiled`` without its attribute reads of a pybind11 object: about 4 us a step on
        this machine), for the ports the diagram gave it: packed inputs, a hosted sensor, no F_p output
        and no selection input (the fused paper diagram); ``_update_compiled`` itself otherwise."""
        if self._packed is None or self._sensor is None or self._S_in is not None or self._with_F_p:
            return lambda context, state: self._update_compiled(context, state, False)
        P, update, inputs = self._P, cc.update, self._packed.Eval
        reaction, joint = self._reaction.Eval, self._sensor["joint"]
        noise = (lambda context: _ZERO3) if self._noise is None else self._noise.Eval
        if self._imp is not None:
            A, B, C, D, K = self._imp

            def hosting(context, state):
                hosted_update(P, A, B, C, D, K, inputs(context), reaction(context)[joint].translational(),
                              noise(context), state.get_mutable_value(0), state.get_mutable_value(1),
                              state.get_mutable_value(2), True)
            return hosting

        def step(context, state):
            update(P, inputs(context), reaction(context)[joint].translational(), noise(context),
                   state.get_mutable_value(0), state.get_mutable_value(1), True)
        return step

    def _update_compiled(self, context, discrete_state, initial):
        held = discrete_state.get_mutable_value(0)
        P = self._P
        if self._S_in is not None:      # the supervisor's selection: one set of constants per selection read
            key = tuple(self._S_in.Eval(context))
            P = self._P_by_S.get(key)
            if P is None:
                P = self._P_by_S[key] = self._constants(np.array(key))
        if self._packed is not None:
            u = self._packed.Eval(context)
        else:
            u = np.concatenate([p.Eval(context) for p in (self._state, self._x_d, self._xdot_d, self._xddot_d,
                                                          self._F_f, self._F_d) if p is not None])
        sensor = self._sensor
        if sensor is None:
            cc.update(P, u, _ZERO3, _ZERO3, held, _ZERO3, False)
        else:       # discrete_state starts as a copy of the current state: z_n, stepped in place
            F_Jc = self._reaction.Eval(context)[sensor["joint"]].translational()
            noise = _ZERO3 if self._noise is None else self._noise.Eval(context)
            if self._imp is not None:   # the filters are not stepped at t = 0
                hosted_update(P, *self._imp, u, F_Jc, noise, held, discrete_state.get_mutable_value(1),
                              discrete_state.get_mutable_value(2), not initial)
            else:
                cc.update(P, u, F_Jc, noise, held, discrete_state.get_mutable_value(1), not initial)
        if self._with_F_p:
            J = kin.task_kinematics(u[:6], self._frame)[1]
            held[12:18] = np.linalg.solve(J.T, held[:6])
