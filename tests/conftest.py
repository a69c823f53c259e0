import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

from heavyarm.systems.kinematics import Q_HOME, Q_LOWER, Q_UPPER  # noqa: E402


def random_joint_vectors(n: int, seed: int = 0, equal_split: bool = False) -> np.ndarray:
    """n joint vectors uniform in Table 1's ranges (telescopes split equally when asked)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(Q_LOWER, Q_UPPER, size=(n, 6))
    if equal_split:
        u = rng.uniform(0.0, min(Q_UPPER[3] - Q_HOME[3], Q_UPPER[4] - Q_HOME[4]), size=n)
        q[:, 3], q[:, 4] = Q_HOME[3] + u, Q_HOME[4] + u
    return q


def corner_joint_vectors() -> np.ndarray:
    idx = np.array(np.meshgrid(*[[0, 1]] * 6, indexing="ij")).reshape(6, -1).T
    return np.where(idx == 0, Q_LOWER, Q_UPPER)


@pytest.fixture(scope="session")
def model_plant():
    from heavyarm.diagrams.recipe.plant import make_model_plant
    plant = make_model_plant()
    return plant, plant.CreateDefaultContext()
