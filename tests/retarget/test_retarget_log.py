"""Retargeting logs: an imported Xsens log in, an /operator/reference log out."""

from __future__ import annotations

import numpy as np
import pytest
from mvn_streams import human, write_segment_csv
from scipy.spatial.transform import Rotation

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.importers.xsens import import_xsens
from teleoplog.errors import LogFormatError
from teleoplog.log import LogReader
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.retarget import read_xsens_segment_csv, retarget
from teleoplog.retarget.logs import read_human_log, retarget_log


def _motion():
    def move(s):
        return {"RightHand": np.array([0.1 * s, -0.18, 0.95 + 0.2 * s]),
                "Pelvis": np.array([0.0, 0.0, 1.0 - 0.1 * s])}

    def turn(s):
        return {"T8": Rotation.from_euler("y", 0.3 * s), "Head": Rotation.from_euler("z", 0.2 * s)}

    return human(n=40, positions=move, orientations=turn, heading=0.4)


@pytest.fixture
def human_log(tmp_path):
    csv = tmp_path / "takes" / "p1.csv"
    csv.parent.mkdir()
    write_segment_csv(csv, _motion())
    [log] = import_xsens([csv], tmp_path / "human")
    return csv, log


def test_human_log_reads_as_the_csv(human_log):
    csv, log = human_log
    from_log, from_csv = read_human_log(log), read_xsens_segment_csv(csv)
    assert np.array_equal(from_log.stamps_ns, from_csv.stamps_ns)
    assert np.allclose(from_log.positions, from_csv.positions, atol=1e-12)
    assert np.allclose(from_log.orientations_wxyz, from_csv.orientations_wxyz, atol=1e-12)


def test_retarget_log_writes_the_references(human_log, tmp_path, robot):
    csv, log = human_log
    out, reference = retarget_log(log, tmp_path / "ref.mcap")
    reader = LogReader(out)
    columns = reader.columns(OPERATOR_REFERENCE)
    assert columns.names == REFERENCE_CHANNELS
    expected = retarget(read_xsens_segment_csv(csv), robot)
    assert np.allclose(columns.values, expected.values, atol=1e-12)
    assert np.array_equal(columns.stamps_ns, expected.stamps_ns)
    meta = reader.metadata()
    assert meta["demonstration"]["retargeted"] == "true"
    assert meta["demonstration"]["dataset"] == "xsens"
    assert meta["provenance"]["command"] == "retarget"


def test_a_log_without_segments_is_refused(human_log, tmp_path):
    _, log = human_log
    out, _ = retarget_log(log, tmp_path / "ref.mcap")
    with pytest.raises(LogFormatError, match="no topic /operator/segments"):
        read_human_log(out)


def test_batch_retarget_then_batch_track_a_folder(tmp_path):
    """`batch retarget` turns every human log of a folder into references (same layout),
    `batch track` runs the IK over those; a re-run skips what is complete."""
    from click.testing import CliRunner

    from teleoplog_cli.main import cli

    takes = tmp_path / "takes" / "raise"
    takes.mkdir(parents=True)
    for k in (1, 2):
        write_segment_csv(takes / f"p{k}.csv", _motion())
    humans = import_xsens([takes], tmp_path / "human")
    runner = CliRunner()
    result = runner.invoke(cli, ["batch", "retarget", str(tmp_path / "human"), "--out",
                                 str(tmp_path / "ref"), "--workers", "2"])
    assert result.exit_code == 0, result.output
    assert "2 retargeted, 0 already complete, 0 failed" in result.output
    references = sorted((tmp_path / "ref").rglob("*.mcap"))
    assert [p.relative_to(tmp_path / "ref") for p in references] == \
        [p.relative_to(tmp_path / "human") for p in sorted(humans)]
    single = tmp_path / "single.mcap"
    retarget_log(humans[0], single)
    np.testing.assert_array_equal(LogReader(references[0]).columns(OPERATOR_REFERENCE).values,
                                  LogReader(single).columns(OPERATOR_REFERENCE).values)
    again = runner.invoke(cli, ["batch", "retarget", str(tmp_path / "human"), "--out",
                                str(tmp_path / "ref")])
    assert "0 retargeted, 2 already complete" in again.output
    tracked = runner.invoke(cli, ["batch", "track", str(tmp_path / "ref"), "--out",
                                  str(tmp_path / "track"), "--settle-ticks", "50"])
    assert tracked.exit_code == 0, tracked.output
    assert len(list((tmp_path / "track").rglob("*.mcap"))) == 2
    assert "/robot/joint_states" in LogReader(next((tmp_path / "track").rglob("*.mcap"))).topics()
