"""Known contact signals laid over real (short) runs, for the place report and playback tests before and
independently of the contact physics: every force metric of them is known in closed form."""
import numpy as np

F_SET = 2000.0
TAU = 0.03          # s, time constant of the first-order force response
PHASE_STARTS = (0.2, 0.4, 0.6, 0.9)     # s: descend, force ramp (contact detection), hold, lift-off


def phases(t):
    a, b, c, d = PHASE_STARTS
    return np.select([t < a, t < b, t < c, t < d], [0, 1, 2, 3], 4).astype(float)


def add_contact(r, gain=1.0, gap=None, bias=0.0, friction=0.1):
    """Adds ``contact``, ``F_contact`` and ``events`` to the RunResult ``r``: F_true = gain F_SET (1 -
    exp(-(t - t_c) / TAU)) from the contact detection t_c to lift-off, zero inside ``gap`` (t0, t1); the
    sensor reads F_true + bias; the tangential force is ``friction`` F_true along x.  Returns ``r``."""
    t = r.t
    ph = phases(t)
    t_c, t_h, t_l = PHASE_STARTS[1:]
    F = np.where((t >= t_c) & (t < t_l), gain * F_SET * (1 - np.exp(-(t - t_c) / TAU)), 0.0)
    if gap is not None:
        F[(t >= gap[0]) & (t < gap[1])] = 0.0
    F_set = np.where(ph == 2, F_SET * (t - t_c) / (t_h - t_c), np.where(ph == 3, F_SET, 0.0))
    r.signals["contact"] = np.c_[F, F + bias, F_set, F / 2e7, ph]
    r.columns["contact"] = ("F_true", "F_est", "F_set", "penetration", "phase")
    r.units["contact"] = ("N", "N", "N", "m", "1")
    r.signals["F_contact"] = np.c_[friction * F, 0 * F, F]
    r.columns["F_contact"], r.units["F_contact"] = ("x", "y", "z"), ("N",) * 3
    r.events = [(t_c, "contact", "F_est 212 N > threshold 200 N"), (t_c, "selection", "z -> force"),
                (t_l, "selection", "z -> position")]
    return r


class Bed:
    """A bed config as the place scenario's ``place.bed`` has it (the fields the playback reads)."""
    center_x, center_y, height, size_x, size_y = 2.265, 12.0, -0.6, 2.4, 6.0
