"""read_xsens_segment_csv: the pN.csv layout, its options and its bad files."""

from __future__ import annotations

import numpy as np
import pytest
from mvn_streams import DATA_DIR, DATA_MISSING, human, write_segment_csv
from scipy.spatial.transform import Rotation

from teleoplog.errors import ConfigError, ImportFormatError
from teleoplog.retarget import MVN_SEGMENTS, read_xsens_segment_csv


def test_round_trip_of_a_written_file(tmp_path):
    motion = human(n=12, orientations=lambda s: {"Head": Rotation.from_euler("z", 0.5 * s)})
    path = tmp_path / "p1.csv"
    write_segment_csv(path, motion)
    read = read_xsens_segment_csv(path)
    assert read.segment_names == MVN_SEGMENTS
    assert np.allclose(read.positions, motion.positions)
    assert np.allclose(read.orientations_wxyz, motion.orientations_wxyz)
    assert np.allclose(np.linalg.norm(read.orientations_wxyz, axis=2), 1.0)
    assert read.stamps_ns.dtype == np.int64
    assert read.stamps_ns.tolist() == [k * 10_000_000 for k in range(12)]


def test_unit_quaternions_and_rate_option(tmp_path):
    path = tmp_path / "unit.csv"
    write_segment_csv(path, human(n=5), degree_scaled=False)
    read = read_xsens_segment_csv(path, rate_hz=60.0)
    assert np.allclose(read.orientations_wxyz[..., 0], 1.0)
    assert read.stamps_ns.tolist() == [round(k * 1e9 / 60.0) for k in range(5)]


@pytest.mark.parametrize(
    "content, message",
    [
        ("", "is empty"),
        ("\n\n", "is empty"),
        ("1,2,3\n", "row 1 has 3 columns, expected 161"),
        (",".join(["0"] * 160 + ["abc"]) + "\n", "row 1, column 161: 'abc' is not a number"),
        (",".join(["0"] * 161) + "\n", "row 1: the Pelvis quaternion is zero"),
        (",".join(["nan"] * 161) + "\n", "'nan' is not a finite number"),
    ],
)
def test_bad_files_raise_one_line_import_errors(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ImportFormatError, match=message) as error:
        read_xsens_segment_csv(path)
    assert "\n" not in str(error.value) and "bad.csv" in str(error.value)


def test_binary_file_and_bad_rate(tmp_path):
    path = tmp_path / "blob.csv"
    path.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ImportFormatError, match="blob.csv"):
        read_xsens_segment_csv(path)
    with pytest.raises(ConfigError, match="rate"):
        read_xsens_segment_csv(path, rate_hz=0.0)


@pytest.mark.skipif(not DATA_DIR.exists(), reason=DATA_MISSING)
@pytest.mark.parametrize("take", range(1, 7))
def test_recorded_files(take):
    path = DATA_DIR / f"p{take}.csv"
    motion = read_xsens_segment_csv(path)
    raw = np.loadtxt(path, delimiter=",")
    assert len(motion) == len(raw) > 200
    assert np.array_equal(motion.position("RightHand"), raw[:, 70:73])
    assert np.array_equal(motion.position("LeftHand"), raw[:, 98:101])
    head = motion.position("Head")[0]
    assert 1.4 < head[2] < 2.0  # z up, standing
