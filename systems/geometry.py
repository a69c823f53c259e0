"""The arm's Table 1 (paper section 2.1): the DH lengths, the home pose, the joint ranges and names.

The numbers that ``kinematics`` and its compiled twin ``compiled`` share, kept below both so that
neither imports the other's constants; ``kinematics`` hands them on under its own name.  SI units.
"""
import numpy as np

# Table 1, in metres.
A0 = 1.392
D2 = 0.904
A4 = 0.031
A6 = 1.308

Q_HOME = np.array([0.0, np.pi, -np.pi / 2, 0.42, 10.16485, -np.pi / 2])
Q_LOWER = np.array([0.0, np.radians(175.0), np.radians(-100.0), 0.42, 10.16485, np.radians(-92.0)])
Q_UPPER = np.array([0.65, np.radians(185.0), np.radians(-80.0), 7.02, 14.196, np.radians(-88.0)])
JOINT_NAMES = ("q1_lift", "q2_luff", "q3_slew", "q4_telescope1", "q5_telescope2", "q6_wrist")
JOINT_IS_PRISMATIC = np.array([True, False, False, True, True, False])
