"""The support polygon of S1's balance inequality: convex hull of the two feet, shrunk.

Each foot's footprint is the rectangle of its URDF collision box (the iCub Gazebo models
have one under each foot) expressed in the sole frame, or, for models whose feet are
meshes, :data:`DEFAULT_FOOTPRINT`. The polygon is the convex hull of the eight corners
in the world frame, as half-planes ``normals @ p <= offsets``; shrinking by a margin
moves every edge inward by that distance.
"""

from __future__ import annotations

import functools
import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

DEFAULT_FOOTPRINT = (-0.0535, 0.1065, -0.036, 0.036)
"""(x_min, x_max, y_min, y_max) of a foot in its sole frame, m (the iCub v2.7 sole box)."""


@dataclass(frozen=True)
class SupportPolygon:
    """A convex polygon on the ground as half-planes ``normals @ xy <= offsets``.

    ``vertices`` (counter-clockwise, k x 2) and the k edges' outward unit ``normals``.
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray

    def shrunk(self, margin: float) -> SupportPolygon:
        """The polygon with every edge moved inward by ``margin`` (m).

        The vertices are the intersections of consecutive moved edges (valid while the
        margin is smaller than the polygon's inradius, which the caller checks).
        """
        offsets = self.offsets - margin
        previous = np.roll(np.arange(len(offsets)), 1)
        vertices = np.array([
            np.linalg.solve(
                np.stack([self.normals[p], self.normals[i]]), [offsets[p], offsets[i]]
            )
            for i, p in enumerate(previous)
        ])
        return SupportPolygon(vertices, self.normals, offsets)

    def is_valid(self) -> bool:
        """True when every vertex satisfies every half-plane (a non-degenerate polygon)."""
        slack = self.vertices @ self.normals.T - self.offsets
        return bool(np.all(slack <= 1e-9)) and len(self.vertices) >= 3

    def signed_distance(self, xy: np.ndarray) -> float:
        """max over edges of ``n.p - d``: negative inside (the depth), positive outside."""
        return float(np.max(self.normals @ np.asarray(xy)[:2] - self.offsets))

    def contains(self, xy: np.ndarray, tolerance: float = 0.0) -> bool:
        """True when the point is inside, up to ``tolerance`` (m)."""
        return self.signed_distance(xy) <= tolerance

    def x_range_at(self, y: float) -> tuple[float, float]:
        """The interval of x inside the polygon at ordinate y (empty if lo > hi)."""
        lo, hi = -np.inf, np.inf
        for (nx, ny), d in zip(self.normals, self.offsets, strict=True):
            bound = d - ny * y
            if abs(nx) < 1e-12:
                if bound < 0.0:
                    return np.inf, -np.inf
            elif nx > 0.0:
                hi = min(hi, bound / nx)
            else:
                lo = max(lo, bound / nx)
        return lo, hi


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of 2D points (Andrew's monotone chain), no collinear."""
    pts = np.unique(np.round(np.asarray(points, dtype=np.float64), 12), axis=0)
    if len(pts) < 3:
        raise ValueError("a support polygon needs at least three distinct points")

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def polygon_from_points(points: np.ndarray, min_edge: float = 1e-3) -> SupportPolygon:
    """Half-plane form of the convex hull of ``points`` (edges shorter than min_edge dropped)."""
    hull = convex_hull(points)
    edges = np.roll(hull, -1, axis=0) - hull
    hull = hull[np.linalg.norm(edges, axis=1) >= min_edge]
    edges = np.roll(hull, -1, axis=0) - hull
    lengths = np.linalg.norm(edges, axis=1)
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1) / lengths[:, None]
    offsets = np.einsum("ij,ij->i", normals, hull)
    return SupportPolygon(hull, normals, offsets)


def foot_footprint(urdf_path: str, foot_link: str, sole_from_foot: pin.SE3) -> np.ndarray:
    """Corners (4 x 3) of a foot's collision box bottom in its sole frame, else the default.

    ``sole_from_foot`` is the placement of the foot link in the sole frame.
    """
    box = _collision_box(urdf_path, foot_link)
    if box is None:
        x0, x1, y0, y1 = DEFAULT_FOOTPRINT
        return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
    size, origin = box
    sx, sy = 0.5 * size[0], 0.5 * size[1]
    corners_box = np.array([[-sx, -sy, 0.0], [sx, -sy, 0.0], [sx, sy, 0.0], [-sx, sy, 0.0]])
    foot_points = (origin.rotation @ corners_box.T).T + origin.translation
    sole_points = (sole_from_foot.rotation @ foot_points.T).T + sole_from_foot.translation
    sole_points[:, 2] = 0.0
    return sole_points


def _collision_box(urdf_path: str, link_name: str) -> tuple[np.ndarray, pin.SE3] | None:
    """(size, origin) of the first <box> collision of a link in a URDF, or None."""
    try:
        status = os.stat(urdf_path)
    except OSError:
        return None
    version = (status.st_mtime_ns, status.st_size, status.st_ino)
    box = _collision_boxes(urdf_path, version).get(link_name)
    if box is None:
        return None
    size, xyz, rpy = (np.array(v) for v in box)
    return size, pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


@functools.lru_cache(maxsize=8)
def _collision_boxes(urdf_path: str, version: tuple[int, int, int],
                     ) -> dict[str, tuple[tuple[float, ...], ...]]:
    """Per link, (size, xyz, rpy) of its first readable <box> collision; parsed once per
    URDF version (mtime, size, inode): every IK reset needs the feet's, and parsing the
    iCub URDF takes ~5 ms. A link whose box lacks three readable numbers per
    attribute has no entry."""
    try:
        root = ElementTree.parse(urdf_path).getroot()
    except (OSError, ElementTree.ParseError):
        return {}
    boxes = {}
    for link in root.iter("link"):
        for collision in link.iter("collision"):
            box = collision.find("geometry/box")
            if box is None:
                continue
            origin = collision.find("origin")
            xyz, rpy = "0 0 0", "0 0 0"
            if origin is not None:
                xyz, rpy = origin.get("xyz", "0 0 0"), origin.get("rpy", "0 0 0")
            try:
                numbers = tuple(tuple(float(v) for v in text.split())
                                for text in (box.get("size", "0 0 0"), xyz, rpy))
            except ValueError:
                continue
            if all(len(triple) == 3 for triple in numbers):
                boxes.setdefault(link.get("name"), numbers)
    return boxes
