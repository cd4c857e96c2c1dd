"""S1's balance inequality as a limit object: the CoM (or the ZMP) in the support polygon.

    "com":  N (c_xy + J_com,xy qdot dt) <= d - margin                (static, linearised)
    "zmp":  N zmp(qdot) <= d - margin, zmp = c_xy - c_z / g (J_com,xy qdot - cdot_prev) / dt
            N (c_xy + J_com,xy qdot (dt + alpha)) <= d - margin - zmp_com_depth
            (the capture point xi = c + alpha cdot, :func:`capture_lead`, in the CoM's rows)

N, d: the support polygon's outward normals and offsets (:mod:`support_polygon`), taken
where the feet are at the IK's reset. The rows are written into the QP's preallocated
inequality arrays ``C qdot <= upper``.
"""

from __future__ import annotations

import math

import numpy as np

from teleoplog.control.config import IKConfig
from teleoplog.control.kinematics import Kinematics
from teleoplog.control.support_polygon import SupportPolygon
from teleoplog.errors import ConfigError

ZMP_COM_DEPTH = IKConfig.zmp_com_depth
"""The default of ``IKConfig.zmp_com_depth``: in "zmp" mode, how far (m) inside the ZMP's
polygon the CoM's projection is held.

Cart-table: c_ddot = g / c_z (c - zmp). A CoM at rest on the ZMP polygon's edge can only be
accelerated outward (or held): the ZMP rows allow it at most g / c_z times its depth
inward, so from depth 0 it never comes back. Held ZMP_COM_DEPTH inside, it can always be
accelerated back by g ZMP_COM_DEPTH / c_z (0.18 m/s^2 on the iCub at home)."""


def capture_lead(com_height: float, gravity: float, dt: float) -> float:
    """alpha of the discrete capture point ``xi_k = c_k + alpha cdot_(k-1)`` (s).

    With the ZMP rows' finite-difference cart-table model, ``cdot_k = cdot_(k-1) +
    omega^2 dt (c_k - zmp_k)`` (omega^2 = g / c_z) and ``c_(k+1) = c_k + cdot_k dt``, this
    alpha (the positive root of ``omega^2 alpha^2 + omega^2 dt alpha - 1 = 0``, about
    1/omega - dt/2) makes ``xi_(k+1) - zmp_k = lambda (xi_k - zmp_k)``, lambda =
    1 / (1 - alpha omega^2 dt) > 1: the capture point diverges from the ZMP, the CoM
    converges to it. So while xi stays in a polygon, a ZMP in that polygon (zmp = xi) keeps
    it there and the CoM with it: the state stays viable; a CoM moving toward an edge too
    fast to be stopped with the ZMP inside has its xi beyond it.
    """
    return 0.5 * (math.sqrt(dt * dt + 4.0 * com_height / gravity) - dt)


class SupportPolygonLimit:
    """The support rows of S1: m rows ("com"), or m ZMP rows after m capture-point rows.

    :meth:`place` fixes the polygons (at the IK's reset); per tick, :meth:`fill` writes
    the rows, :meth:`record` keeps the CoM velocity the ZMP rows need at the next tick.
    ``horizon``: how far ahead (s) the CoM's rows look (dt, or dt + alpha in "zmp" mode;
    the relaxed com_x cost aims that far ahead too).
    """

    def __init__(self, method: str, margin: float, zmp_com_depth: float, gravity: float) -> None:
        self.zmp = method == "zmp"
        self.margin, self.depth, self.gravity = margin, zmp_com_depth, gravity
        self.horizon = 0.0

    def place(self, polygon: SupportPolygon, nv: int) -> int:
        """Fix the polygons from the feet's (``polygon``); returns the number of rows."""
        shrunk = polygon.shrunk(self.margin)
        if not shrunk.is_valid():
            raise ConfigError(f"support margin {self.margin} m is larger than the feet allow")
        # The CoM's own polygon: the ZMP's shrunk by zmp_com_depth in "zmp" mode (a CoM at
        # rest on the ZMP's edge could not be brought back), the same polygon otherwise.
        com_polygon = shrunk.shrunk(self.depth) if self.zmp else shrunk
        if not com_polygon.is_valid():
            raise ConfigError(
                f"support margin {self.margin} m plus the CoM's "
                f"{self.depth} m inside the ZMP's polygon is larger than the feet allow"
            )
        self.polygon, self.shrunk, self.com_polygon = polygon, shrunk, com_polygon
        self.x_range = (com_polygon.vertices[:, 0].min(), com_polygon.vertices[:, 0].max())
        """The CoM polygon's x extent: a com_x target outside it is infeasible."""
        self._normals = com_polygon.normals.copy()
        self._offsets = com_polygon.offsets.copy()
        self._zmp_offsets = shrunk.offsets.copy()
        self.m = len(shrunk.offsets)
        self._NJ = np.zeros((self.m, nv))
        self._com_velocity = np.zeros(3)
        return self.m * (2 if self.zmp else 1)

    def fill(self, kinematics: Kinematics, dt: float, C: np.ndarray, upper: np.ndarray) -> None:
        """Write the tick's rows ``C qdot <= upper`` (the linearised CoM / ZMP)."""
        com, normals, m = kinematics.com, self._normals, self.m
        NJ = np.matmul(normals, kinematics.com_jacobian[:2], out=self._NJ)
        np.subtract(self._offsets, normals @ com[:2], out=upper[:m])
        if not self.zmp:
            np.multiply(NJ, dt, out=C[:m])
            self.horizon = dt
            return
        # Capture point xi = c + alpha cdot instead of c + cdot dt (see capture_lead).
        horizon = self.horizon = dt + capture_lead(com[2], self.gravity, dt)
        np.multiply(NJ, horizon, out=C[:m])
        lever = com[2] / (self.gravity * dt)
        np.multiply(NJ, -lever, out=C[m:])
        zmp_depth = self._zmp_offsets - normals @ com[:2]
        upper[m:] = zmp_depth - lever * (normals @ self._com_velocity[:2])

    def relax(self, dropped: tuple[str, ...], dt: float, C: np.ndarray, upper: np.ndarray) -> None:
        """Rewrite filled rows for a relaxation level: "zmp" drops the ZMP rows (the capture
        point's become the CoM's static ones), "support_polygon" drops every row."""
        m = self.m
        if "zmp" in dropped:
            np.multiply(self._NJ, dt, out=C[:m])
            C[m:] = 0.0
            upper[m:] = np.inf
        if "support_polygon" in dropped:
            C[:m] = 0.0
            upper[:m] = np.inf

    def record(self, kinematics: Kinematics, velocity: np.ndarray) -> None:
        """Keep the CoM velocity of the step just taken (the ZMP rows' cdot_prev)."""
        if self.zmp:
            self._com_velocity = kinematics.com_jacobian @ velocity
