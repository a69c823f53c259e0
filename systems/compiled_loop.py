"""One control period of figure 5's discrete blocks in one compiled call, for a loop that steps its own
plant (the MuJoCo engine, ``diagrams/run/mujoco_engine.py``; docs/mujoco.md).

Nothing here is a law of its own: it chains the blocks the Drake diagram wires, each from the same
definition, in the diagram's order (docs/figure5.md, "Timing"):

  the impedance filter of eqs. 12-13   ``impedance.impedance_state_space``'s (A, B, C, D), exact ZOH
  the force loop of eq. 25             ``force.force_law_matrix`` (F_f = (1 + K_fp) F_d - K_fp F_e)
  the position loop, eqs. 14-26        ``compiled.update`` with the controller's own constants (and the
                                       hosted force sensor's filter), as ``SlidingModeController`` calls it
  the actuators' effort limits         the Saturation block, clip(tau_cmd, -limits, limits)

tests/test_mujoco.py holds the loop built on it equal to the Drake diagram's logs.

``hosted_update`` is the same chain inside the Drake diagram: the position loop's update hosting the
impedance filter and the force loop (``SlidingModeController.host_impedance``), each product summed as
Drake's C++ blocks sum it, so that the run is the separate blocks' bit for bit (tests/test_compiled.py).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from heavyarm.systems.compiled import P_ALPHA, joint_forces, update, weld_force

# The log of one run, one row per instant: its columns by signal (``LOG_LAYOUT``) and where each starts
LOG_LAYOUT = (("state", 12), ("x_d", 6), ("xdot_d", 6), ("s", 6), ("F_e", 3), ("tau_cmd", 6), ("tau", 6))
Y_AT, S_AT, F_E_AT, CMD_AT, TAU_AT, LOG_WIDTH = 12, 24, 30, 33, 39, 45


@njit(cache=True)
def discrete_period(P, A, B, C, D, K, r, z, zF, F_Jc, L, k, u, held, limits, force, at_rest):
    """One period of the discrete loop at row ``k`` of the log ``L`` (``LOG_LAYOUT``): from its state
    x_k, it writes the row's x_d, xdot_d, s, F_e, tau_cmd and tau.  From k = 1 on the impedance filter and
    the force sensor's filter step (Drake's first periodic event; the initialization event does not).

    ``P``: ``compiled.law_constants`` (with the hosted sensor's alpha and reading at rest); (A, B, C, D):
    the impedance filter; K (3 x 6): eq. 25's gain; ``r``: the plan's row (39, ``parts.PLAN_LAYOUT``) the
    loop reads; ``z`` (6) and ``zF`` (3): the impedance filter's and the sensor's states before this
    period, stepped in place; ``F_Jc``: the weld's reaction of the step that ended at ``x`` (tool
    frame); ``u``: the packed inputs of ``update`` (30, or 36 with a force loop
    and F_d: ``force`` 0 none, 1 F_f, 2 F_f and F_d); ``held``: the update's held outputs.
    Without a hosted filter (P's alpha 0) zF is the raw reading of the weld, ``weld_force`` (``at_rest``
    before the plant's first step)."""
    step = k >= 1
    x = L[k, 0:12]
    out_y = np.empty(18)
    nD = D.shape[1]
    for i in range(18):
        acc = 0.0
        for j in range(6):
            acc += C[i, j] * z[j]
        for j in range(21):
            acc += D[i, j] * r[18 + j]
        for j in range(3):
            acc += D[i, nD - 3 + j] * zF[j]
        out_y[i] = acc
    for i in range(12):
        u[i] = x[i]
    for i in range(18):
        u[12 + i] = out_y[i]
    if force >= 1:
        for i in range(3):
            acc = 0.0
            for j in range(3):
                acc += K[i, j] * r[36 + j] + K[i, 3 + j] * zF[j]
            u[30 + i] = acc
    if force == 2:
        for i in range(3):
            u[33 + i] = r[36 + i]
    if step:
        z_new = np.empty(6)
        for i in range(6):
            acc = 0.0
            for j in range(6):
                acc += A[i, j] * z[j]
            for j in range(3):
                acc += B[i, 18 + j] * r[36 + j] + B[i, 21 + j] * zF[j]
            z_new[i] = acc
        for i in range(6):
            z[i] = z_new[i]
    filtered = P[P_ALPHA] > 0.0         # the hosted sensor's filter
    noise = np.zeros(3)
    update(P, u, F_Jc, noise, held, zF, step and filtered)
    if step and not filtered:
        F = weld_force(F_Jc, x[:6], at_rest)
        for i in range(3):
            zF[i] = F[i]
    _log_row(L, k, held, zF, limits)
    for i in range(12):
        L[k, Y_AT + i] = out_y[i]


@njit(cache=True)
def _products(M, x, y):
    """y = M x, each row summed in column order from zero, as Drake's AffineSystem computes C x, D u,
    A x and B u (Eigen's matrix-vector product; ``hosted_update``)."""
    for i in range(M.shape[0]):
        acc = 0.0
        for j in range(M.shape[1]):
            acc += M[i, j] * x[j]
        y[i] = acc


@njit(cache=True)
def hosted_update(P, A, B, C, D, K, r, F_Jc, noise, held, zF, g, step):
    """One period of the position loop with the impedance filter and the force loop in it, as the
    diagram of separate blocks computes them (bit for bit: ``SlidingModeController.host_impedance``):

      eqs. 12-13: y = C w + D u_i and, with ``step``, w+ = A w + B u_i, u_i = [x_r, xdot_r, xddot_r,
                  F_I, F_e] (``parts.add_impedance``'s LinearSystem; y = [x_d, xdot_d, xddot_d, e])
      eq. 25:     F_f = K [F_I, F_e], where K has rows (``parts.add_force_loop``'s MatrixGain)
      eqs. 14-26: ``compiled.update`` on [q, v, x_d, xdot_d, xddot_d, F_f, F_d], which also steps the
                  hosted force sensor's filter ``zF`` (F_e, read here before it steps) with ``step``

    ``r``: the packed inputs [q, v (12), x_r, xdot_r, xddot_r (18), F_I (3), and F_d (3) under a task
    mixing]; ``g`` = [w (6), x_d (6), xdot_d (6)]: the filter's state and the outputs the logs read,
    written in place, as are ``held`` and ``zF``."""
    ui, y, tmp = np.empty(24), np.empty(21), np.empty(21)
    for i in range(21):
        ui[i] = r[12 + i]
    for i in range(3):
        ui[21 + i] = zF[i]
    w = g[0:6]          # the filter's state, overwritten only once both of its products are taken
    _products(C, w, y)
    _products(D, ui, tmp)
    u = np.zeros(36)
    for i in range(12):
        u[i] = r[i]
    for i in range(18):
        u[12 + i] = y[i] + tmp[i]
    if K.shape[0] == 3:
        f = np.empty(6)
        for i in range(3):
            f[i], f[3 + i] = r[30 + i], zF[i]
        _products(K, f, tmp)
        for i in range(3):
            u[30 + i] = tmp[i]
    if r.shape[0] == 36:
        for i in range(3):
            u[33 + i] = r[33 + i]
    update(P, u, F_Jc, noise, held, zF, step)
    for i in range(12):
        g[6 + i] = u[12 + i]
    if step:
        _products(A, w, tmp)
        _products(B, ui, y)
        for i in range(6):
            g[i] = tmp[i] + y[i]


@njit(cache=True)
def _log_row(L, k, held, zF, limits):
    """s (held[6:12]), F_e, tau_cmd (held[0:6]) and the saturated tau into row k of the log."""
    for i in range(6):
        L[k, S_AT + i] = held[6 + i]
        L[k, CMD_AT + i] = held[i]
        L[k, TAU_AT + i] = min(max(held[i], -limits[i]), limits[i])
    for i in range(3):
        L[k, F_E_AT + i] = zF[i]


@njit(cache=True)
def computed_torque_period(chain, r, q, v, kp, kd, friction, out):
    """Computed torque from (q, v) on the plan row ``r``: Drake's InverseDynamicsController on the model
    ``chain``, M (a_r + kp (q_r - q) + kd (v_r - v)) + C v - tau_g (``compiled.joint_forces``), plus the
    believed friction f_v qdot + f_s tanh(qdot / v_s) (``friction`` = [f_v, f_s, v_s]), into ``out``."""
    a = np.empty(6)
    for i in range(6):
        a[i] = r[12 + i] + kp * (r[i] - q[i]) + kd * (r[6 + i] - v[i])
    tau = joint_forces(chain, q, v, v, a)
    f_v, f_s, v_s = friction[0], friction[1], friction[2]
    for i in range(6):
        out[i] = tau[i]
        if f_v != 0.0 or f_s != 0.0:
            out[i] += f_v * v[i] + f_s * math.tanh(v[i] / v_s)


@njit(cache=True)
def sensor_period(L, k, zF, F_Jc, alpha, at_rest, cmd, limits):
    """The separate force sensor (the weld's reading rotated into the world, its first-order filter of
    coefficient ``alpha``, stepped from k = 1; raw without a filter) and the command ``cmd`` with its
    saturation into row ``k`` of the log."""
    if k >= 1:
        F = weld_force(F_Jc, L[k, 0:6], at_rest)
        for i in range(3):
            zF[i] = (1.0 - alpha) * zF[i] + alpha * F[i] if alpha > 0.0 else F[i]
    held = np.zeros(12)
    for i in range(6):
        held[i] = cmd[i]
    _log_row(L, k, held, zF, limits)


@njit(cache=True)
def weld_reaction(R9, cfrc, out):
    """The force on the payload from its weld, in the payload's (the tool's) frame: R^T f, with ``R9``
    the body's rotation (9, row-major, world from body) and ``cfrc`` its interaction force with its
    parent [torque (3), force (3)] in world axes (MuJoCo's xmat and cfrc_int).  Written into ``out``."""
    for i in range(3):
        out[i] = R9[i] * cfrc[3] + R9[3 + i] * cfrc[4] + R9[6 + i] * cfrc[5]


_FUNCTIONS = {"Sin": "math.sin", "Cos": "math.cos", "Tan": "math.tan", "Tanh": "math.tanh", "Exp": "math.exp",
              "Log": "math.log", "Sqrt": "math.sqrt", "Abs": "abs", "Atan": "math.atan", "Sinh": "math.sinh",
              "Cosh": "math.cosh"}
_COMPARE = {"Gt": ">", "Lt": "<", "Geq": ">=", "Leq": "<=", "Eq": "==", "Neq": "!="}
_COMPILED: dict = {}        # compile_expressions' functions by their source (one per structure and process)


def _code(e, names, constants) -> str:
    """Python source of the pydrake.symbolic Expression (or float) ``e``: its own tree, term by term in its
    own order (a sum from its constant, a product from its coefficient, as Drake's C++ evaluates them);
    its numbers are ``c[i]``, appended to ``constants``."""
    from pydrake.symbolic import Expression, Formula

    def number(x) -> str:
        constants.append(float(x))
        return f"c[{len(constants) - 1}]"
    if isinstance(e, (float, int)):
        return number(e)
    if isinstance(e, Formula):
        kind = e.get_kind().name
        if kind not in _COMPARE:
            raise ValueError(f"formula {e} is not compiled")
        a, b = e.Unapply()[1]
        return f"({_code(a, names, constants)} {_COMPARE[kind]} {_code(b, names, constants)})"
    if not isinstance(e, Expression):
        raise ValueError(f"{e!r} is not an expression")
    kind, (_, args) = e.get_kind().name, e.Unapply()
    if kind == "Constant":
        return number(e.Evaluate())
    if kind == "Var":
        return names[args[0].get_name()]
    if kind in ("Add", "Mul"):
        out = _code(args[0], names, constants)
        for a in args[1:]:
            out = f"({out} {'+' if kind == 'Add' else '*'} {_code(a, names, constants)})"
        return out
    if kind in ("Div", "Pow"):
        return f"({_code(args[0], names, constants)} {'/' if kind == 'Div' else '**'} {_code(args[1], names, constants)})"
    if kind == "IfThenElse":
        c, a, b = args
        return f"({_code(a, names, constants)} if {_code(c, names, constants)} else {_code(b, names, constants)})"
    if kind in _FUNCTIONS:
        return f"{_FUNCTIONS[kind]}({_code(args[0], names, constants)})"
    raise ValueError(f"expression {e} ({kind}) is not compiled")


def compile_expressions(expressions, time, inputs):
    """(f, c): ``f(t, x, c, out)`` sets out[i] to ``expressions[i]``, pydrake.symbolic Expressions of the
    Variable ``time`` and the Variables ``inputs`` (the entries of x), compiled to one Python function of
    scalar ``math`` (six short expressions: cheaper to call than a numba function, and nothing to compile
    per run) with their numbers in the array ``c``: the very expressions a C++ SymbolicVectorSystem evaluates, in its order of operations
    (``disturbances.symbolic_disturbance``: f_dis and the friction of the Drake diagram), for a loop with no
    Drake diagram.  One compilation per structure and process: expressions that differ in their numbers
    only share it."""
    names = {time.get_name(): "t", **{v.get_name(): f"x[{i}]" for i, v in enumerate(inputs)}}
    constants: list = []
    body = "\n".join(f"    out[{i}] = {_code(e, names, constants)}" for i, e in enumerate(expressions))
    source = f"def applied(t, x, c, out):\n{body}\n"
    if source not in _COMPILED:
        scope = {"math": math}
        exec(source, scope)        # noqa: S102 (the source is built from the expressions' own tree above)
        _COMPILED[source] = scope["applied"]
    return _COMPILED[source], np.array(constants)
