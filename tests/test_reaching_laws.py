"""Reaching laws (eqs. 18-19) and the scalar reaching study of ERRATA section S."""
import dataclasses

import numpy as np
import pytest

from heavyarm.systems.reaching_laws import ReachingLawParams, ipsmc, make_reaching_law, nfal, reaching_study

P = ReachingLawParams()


def test_nfal_by_hand():
    # outer branch: |s|^0.5 tanh(s / 0.1)
    assert nfal(0.5, 0.25, 0.5, 0.01, 0.1) == pytest.approx(0.5 ** 0.5 * np.tanh(5.0), rel=1e-14)
    assert nfal(-0.5, 0.25, 0.5, 0.01, 0.1) == pytest.approx(-0.5 ** 0.5 * np.tanh(5.0), rel=1e-14)
    # inner branch: s mu^(alpha1 - 1) = 0.005 * 0.01^-0.75, and |s| = mu takes it (ERRATA S2)
    assert nfal(0.005, 0.25, 0.5, 0.01, 0.1) == pytest.approx(0.005 * 0.01 ** -0.75, rel=1e-14)
    assert nfal(0.01, 0.25, 0.5, 0.01, 0.1) == pytest.approx(0.01 ** 0.25, rel=1e-14)
    assert nfal(0.005, 0.25, 0.5, 0.01, 0.1, "continuous") == pytest.approx(
        0.005 * 0.01 ** -0.5 * np.tanh(0.1), rel=1e-14)


def test_ipsmc_by_hand():
    s = 0.3
    hand = 35 * 0.3 ** 0.5 * np.tanh(3.0) + 5 * 0.3 ** 3 + 5 * 0.3 ** 2
    assert ipsmc(s, 35, .25, .5, .01, .1, 5, 3, 5, 2) == pytest.approx(hand, rel=1e-14)
    assert ipsmc(-s, 35, .25, .5, .01, .1, 5, 3, 5, 2) == pytest.approx(-hand, rel=1e-14)
    # the literal k2 |s|^2 of eq. 19 does not change sign (ERRATA S1)
    lit = ipsmc(-s, 35, .25, .5, .01, .1, 5, 3, 5, 2, literal=True)
    assert lit == pytest.approx(-hand + 2 * 5 * 0.3 ** 2, rel=1e-14)


@pytest.mark.parametrize("name", ["ipsmc", "power", "sign", "linear"])
def test_every_law_points_back_to_the_surface(name):
    law = make_reaching_law(name, P)
    s = np.concatenate([-np.logspace(-8, 2, 200), np.logspace(-8, 2, 200)])
    assert np.all(s * law(s) > 0)
    assert law(np.array([0.0]))[0] == 0.0


# ERRATA section S table: (t_r [ms], chatter) for s0 = 1, 0.1, -0.1, -1.
TABLE = {
    "ipsmc": [(77, 0), (41, 0), (41, 0), (77, 0)],
    "ipsmc_literal": [(77, 0), (41, 0), (41, 0), (81, 0)],
    "ipsmc_continuous": [(141, 2e-32), (105, 6e-33), (105, 6e-33), (141, 2e-32)],
    "sign": [(29, 2.0e-2), (3, 3.0e-2), (3, 3.0e-2), (29, 2.0e-2)],
    "power": [(54, 3.06e-4), (16, 3.06e-4), (16, 3.06e-4), (54, 3.06e-4)],
}


@pytest.mark.parametrize("case", TABLE)
def test_scalar_reaching_study_reproduces_errata(case):
    p = P
    if case == "ipsmc_literal":
        p = dataclasses.replace(P, literal_k2=True)
    if case == "ipsmc_continuous":
        p = dataclasses.replace(P, nfal_variant="continuous")
    law = make_reaching_law(case.split("_")[0], p)
    for s0, (t_ms, chatter) in zip((1.0, 0.1, -0.1, -1.0), TABLE[case]):
        t_r, ch = reaching_study(law, s0)
        assert round(t_r * 1e3) == t_ms
        assert ch == pytest.approx(chatter, rel=0.05, abs=1e-31)
