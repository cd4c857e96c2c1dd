"""The support polygon: convex hull of the feet, half-planes, shrinking (S1's balance rows)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.control.support_polygon import convex_hull, polygon_from_points


def test_hull_of_a_square_with_inner_and_collinear_points():
    points = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.5, 0.0], [1.0, 0.3]])
    hull = convex_hull(points)
    assert len(hull) == 4
    area = 0.5 * abs(np.dot(hull[:, 0], np.roll(hull[:, 1], -1)) -
                     np.dot(hull[:, 1], np.roll(hull[:, 0], -1)))
    assert area == pytest.approx(1.0)


def test_half_planes_contain_exactly_the_square():
    polygon = polygon_from_points(np.array([[0, 0], [2, 0], [2, 1], [0, 1]], dtype=float))
    assert polygon.contains([1.0, 0.5])
    assert not polygon.contains([2.1, 0.5])
    assert polygon.signed_distance([1.0, 0.5]) == pytest.approx(-0.5)
    shrunk = polygon.shrunk(0.1)
    assert shrunk.is_valid()
    assert shrunk.signed_distance([1.0, 0.5]) == pytest.approx(-0.4)
    assert not shrunk.contains([1.95, 0.5])
    assert shrunk.x_range_at(0.5) == pytest.approx((0.1, 1.9))
    assert np.allclose(sorted(map(tuple, shrunk.vertices)),
                       [(0.1, 0.1), (0.1, 0.9), (1.9, 0.1), (1.9, 0.9)])
    assert not polygon.shrunk(0.6).is_valid()


def test_feet_polygon_at_home(robot):
    q = robot.home_configuration()
    polygon = robot.support_polygon(q)
    corners = robot.foot_corners(q)
    assert corners.shape == (8, 3) and np.allclose(corners[:, 2], 0.0, atol=1e-4)
    xs, ys = corners[:, 0], corners[:, 1]
    assert 0.14 < xs.max() - xs.min() < 0.18  # the 16 cm iCub foot
    assert 0.2 < ys.max() - ys.min() < 0.25  # both feet side by side
    com = robot.center_of_mass(q)
    assert polygon.shrunk(0.02).contains(com[:2])
    assert polygon.contains([0.0, 0.0])  # between the feet is inside the hull


def test_foot_footprint_is_read_again_when_the_urdf_changes(tmp_path):
    import os

    import pinocchio as pin

    from teleoplog.control.support_polygon import DEFAULT_FOOTPRINT, foot_footprint

    urdf = tmp_path / "robot.urdf"

    def write(size: str, when_ns: int) -> None:
        urdf.write_text(f"""<robot name="r"><link name="l_foot"><collision>
            <origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="{size}"/></geometry>
            </collision></link></robot>""")
        os.utime(urdf, ns=(when_ns, when_ns))

    write("0.2 0.1 0.01", 1_000_000_000)
    first = foot_footprint(str(urdf), "l_foot", pin.SE3.Identity())
    assert np.allclose(np.ptp(first[:, :2], axis=0), [0.2, 0.1])
    write("0.3 0.1 0.01", 2_000_000_000)
    second = foot_footprint(str(urdf), "l_foot", pin.SE3.Identity())
    assert np.allclose(np.ptp(second[:, :2], axis=0), [0.3, 0.1])
    x0, x1, y0, y1 = DEFAULT_FOOTPRINT
    missing = foot_footprint(str(urdf), "r_foot", pin.SE3.Identity())
    assert np.allclose(np.ptp(missing[:, :2], axis=0), [x1 - x0, y1 - y0])
    for unreadable in ("0.3 wide 0.01", "0.3 0.1"):  # not a number, too few numbers
        write(unreadable, 3_000_000_000 + len(unreadable))
        fallback = foot_footprint(str(urdf), "l_foot", pin.SE3.Identity())
        assert np.allclose(np.ptp(fallback[:, :2], axis=0), [x1 - x0, y1 - y0])
