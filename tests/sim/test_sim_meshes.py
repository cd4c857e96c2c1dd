"""Vertex-clustering decimation of the visual meshes."""

from __future__ import annotations

import struct

import numpy as np

from teleoplog.sim.meshes import cluster_decimate, read_binary_stl


def _sphere_corners(subdivisions: int = 40, radius: float = 0.05) -> np.ndarray:
    theta = np.linspace(0, np.pi, subdivisions)
    phi = np.linspace(0, 2 * np.pi, 2 * subdivisions)
    grid = np.stack(np.meshgrid(theta, phi, indexing="ij"), -1)
    points = radius * np.stack([np.sin(grid[..., 0]) * np.cos(grid[..., 1]),
                                np.sin(grid[..., 0]) * np.sin(grid[..., 1]),
                                np.cos(grid[..., 0])], -1)
    corners = []
    for i in range(subdivisions - 1):
        for j in range(2 * subdivisions - 1):
            a, b, c, d = points[i, j], points[i + 1, j], points[i + 1, j + 1], points[i, j + 1]
            corners += [a, b, c, a, c, d]
    return np.array(corners)


def test_decimation_reduces_triangles_and_keeps_the_shape():
    corners = _sphere_corners()
    vertices, faces = cluster_decimate(corners, 0.01)
    assert 8 < len(faces) < len(corners) // 3 / 2
    assert faces.min() == 0 and faces.max() == len(vertices) - 1
    assert np.all((faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
                  & (faces[:, 0] != faces[:, 2]))
    assert len(np.unique(np.sort(faces, axis=1), axis=0)) == len(faces)
    radii = np.linalg.norm(vertices, axis=1)
    assert np.all(radii < 0.05 + 1e-9) and np.all(radii > 0.05 - 0.01)


def test_decimation_is_deterministic_and_finer_cells_keep_more():
    corners = _sphere_corners()
    first = cluster_decimate(corners, 0.008)
    second = cluster_decimate(corners.copy(), 0.008)
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    assert len(cluster_decimate(corners, 0.004)[1]) > len(first[1])


def test_binary_stl_is_read_and_other_files_are_not(tmp_path):
    triangles = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 1], [1, 0, 1], [0, 1, 1]]],
                         dtype=np.float32)
    payload = b"x" * 80 + struct.pack("<I", len(triangles))
    for triangle in triangles:
        payload += struct.pack("<3f", 0, 0, 1) + triangle.tobytes() + b"\0\0"
    path = tmp_path / "two.stl"
    path.write_bytes(payload)
    np.testing.assert_array_equal(read_binary_stl(path), triangles.reshape(-1, 3))
    ascii_stl = tmp_path / "ascii.stl"
    ascii_stl.write_text("solid nothing\nendsolid nothing\n" * 5)
    assert read_binary_stl(ascii_stl) is None
