"""Lighter visual meshes for software rendering: vertex-clustering decimation.

The icub-models meshes have 273k triangles; offscreen rendering without a GPU (Mesa's
llvmpipe) spends its time on them. Vertices are snapped to a grid of ``cell`` metres,
each cluster collapses to its mean, and triangles that degenerate or repeat are dropped
(Rossignac and Borrel's clustering). A 6 mm grid keeps the robot's look at the
camera sizes used here (160x120) and divides the triangle count by about 4.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

_STL_TRIANGLE = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])


def read_binary_stl(path: Path | str) -> np.ndarray | None:
    """Triangle corners (3N x 3, float64) of a binary STL; None if not a binary STL."""
    raw = Path(path).read_bytes()
    if len(raw) < 84:
        return None
    count = int(np.frombuffer(raw, np.uint32, 1, 80)[0])
    if len(raw) != 84 + count * _STL_TRIANGLE.itemsize:
        return None
    triangles = np.frombuffer(raw, _STL_TRIANGLE, count, 84)
    return triangles["vertices"].reshape(-1, 3).astype(np.float64)


def cluster_decimate(corners: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V x 3) and triangles (F x 3) of the mesh ``corners`` (3N x 3) on a grid.

    Deterministic: the same corners and cell give the same mesh.
    """
    keys = np.floor(corners / cell).astype(np.int64)
    cells, cluster = np.unique(keys, axis=0, return_inverse=True)
    cluster = cluster.ravel()
    sums = np.zeros((len(cells), 3))
    np.add.at(sums, cluster, corners)
    vertices = sums / np.bincount(cluster, minlength=len(cells))[:, None]
    faces = cluster.reshape(-1, 3)
    distinct = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (
        faces[:, 0] != faces[:, 2])
    faces = faces[distinct]
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    faces = faces[np.sort(first)]
    used = np.unique(faces)
    renumber = np.full(len(vertices), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return vertices[used], renumber[faces]
