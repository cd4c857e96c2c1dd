"""teleoplog: log-centric offline replay and analysis of prescient humanoid teleoperation.

The equation numbers (S1-S30) in docstrings refer to the supplementary material of
Penco, Mouret and Ivaldi, "Prescient teleoperation of humanoid robots" (Humanoids 2023).
"""

__version__ = "0.1.0"
