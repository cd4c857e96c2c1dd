"""Importers: the paper's dataset (CSV, both ways), Xsens segment poses, ROS 1/2 bags."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from rosbags.rosbag1 import Writer as Rosbag1Writer
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.demo_logs import load_demonstrations, write_dataset
from teleoplog.data.importers.andydata import (
    CARTESIAN_COLUMNS,
    export_andydata,
    import_andydata,
    read_andydata,
    write_andydata_layout,
)
from teleoplog.data.importers.csv_common import read_numeric_csv, write_numeric_csv
from teleoplog.data.importers.layout import task_label
from teleoplog.data.importers.rosbag import import_rosbag
from teleoplog.data.importers.xsens import XSENS_SEGMENTS, import_xsens, read_xsens_segments
from teleoplog.data.shared import XSENS_RECORDINGS, missing_reason, shared_path
from teleoplog.errors import ConfigError, ImportFormatError, TeleoplogError
from teleoplog.log import LogReader
from teleoplog.log.topics import OPERATOR_REFERENCE, OPERATOR_SEGMENTS, ROBOT_JOINT_STATES, TF
from teleoplog.timebase import NS_PER_S, TICK_NS
from teleoplog_cli.main import cli

XSENS_DATA = shared_path(XSENS_RECORDINGS)


def _run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _assert_one_line_error(result) -> None:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("teleoplog: error: "), result.stderr
    assert "Traceback" not in result.output


def _outputs(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file()) if folder.exists() else []


def _relative_logs(folder: Path) -> list[Path]:
    return sorted(p.relative_to(folder) for p in folder.rglob("*.mcap"))


# -- CSV ---------------------------------------------------------------------------------
@pytest.mark.parametrize("text", ["1.5,2\r\n3,-4e-3\r\n", "1.5,2,\n3,-4e-3,\n",
                                  "1.5, 2\n\n3 ,-4e-3\n"], ids=["crlf", "trailing-comma",
                                                                "blank-line-and-spaces"])
def test_csv_variants_read_alike(tmp_path: Path, text: str) -> None:
    (tmp_path / "t.csv").write_bytes(text.encode())
    np.testing.assert_array_equal(read_numeric_csv(tmp_path / "t.csv", 2),
                                  [[1.5, 2.0], [3.0, -4e-3]])


def test_csv_write_read_is_exact(tmp_path: Path) -> None:
    table = np.random.default_rng(5).normal(size=(50, 9)) * 10.0 ** np.arange(-4, 5)
    write_numeric_csv(tmp_path / "t.csv", table)
    np.testing.assert_array_equal(read_numeric_csv(tmp_path / "t.csv", (8, 9)), table)
    with pytest.raises(ImportFormatError, match="row 1 has 9 columns, expected 3 or 4"):
        read_numeric_csv(tmp_path / "t.csv", (3, 4))
    with pytest.raises(ImportFormatError, match="is a folder"):
        read_numeric_csv(tmp_path, 9)


# -- the paper's dataset ---------------------------------------------------------------
@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> Path:
    """Generated logs of two datasets: ``<root>/goals`` and ``<root>/obstacles``."""
    root = tmp_path_factory.mktemp("generated")
    write_dataset("goals", root / "goals", seed=0)
    write_dataset("obstacles", root / "obstacles", seed=0)
    return root


def _assert_same_demonstrations(original: Path, imported: Path) -> None:
    logs = _relative_logs(original)
    assert logs and logs == _relative_logs(imported)
    for log in logs:
        a, b = LogReader(original / log), LogReader(imported / log)
        ca, cb = a.columns(OPERATOR_REFERENCE), b.columns(OPERATOR_REFERENCE)
        assert cb.names == REFERENCE_CHANNELS
        np.testing.assert_array_equal(ca.stamps_ns, cb.stamps_ns)
        np.testing.assert_allclose(cb.values, ca.select(REFERENCE_CHANNELS), rtol=0, atol=1e-12)
        for key in ("dataset", "task", "split", "repetition"):
            assert a.metadata()["demonstration"][key] == b.metadata()["demonstration"][key]


def test_andydata_round_trip_with_split_folders(generated: Path, tmp_path: Path) -> None:
    csv_root = tmp_path / "csv"
    written = export_andydata(generated, csv_root, split_folders=True)
    assert len(written) == 17 + 15
    assert sorted(p.name for p in csv_root.iterdir()) == ["datasetGoals", "datasetObstacles"]
    task = csv_root / "datasetGoals" / "reach_bottle_table"
    assert sorted(p.name for p in (task / "train").iterdir())[:3] == ["1.csv", "2.csv", "3.csv"]
    out = tmp_path / "imported"
    result = _run("import", "andydata", csv_root, "--out", out)
    assert result.exit_code == 0, result.output
    assert result.stdout.strip() == f"andydata: wrote 32 logs (13 train, 19 test) to {out}"
    _assert_same_demonstrations(generated, out)  # two datasets: out/<dataset>/<split>/...
    reader = LogReader(out / "goals" / "test" / "reach_bottle_table" / "9.mcap")
    info = reader.metadata()["demonstration"]
    assert (info["source"], info["source_task"], info["source_number"]) == (
        "andydata", "reach_bottle_table", "10")
    inputs = reader.metadata_value("provenance", "inputs")
    assert [i["name"] for i in inputs] == ["10.csv", "p10.csv", "c10.csv"]
    assert all(len(i["sha256"]) == 64 for i in inputs)


def test_andydata_flat_layout_with_test_last(generated: Path, tmp_path: Path) -> None:
    csv_root = tmp_path / "csv"
    write_andydata_layout(sorted((generated / "goals").rglob("*.mcap")), csv_root)
    task = csv_root / "datasetGoals" / "reach_bottle_table"
    assert sorted((p.name for p in task.glob("[0-9]*.csv")), key=lambda n: int(n[:-4])) == [
        f"{n}.csv" for n in range(1, 18)]
    first_test = LogReader(generated / "goals" / "test" / "reach_bottle_table" / "0.mcap")
    np.testing.assert_allclose(read_numeric_csv(task / "p8.csv", 7)[:, 1],
                               first_test.columns(OPERATOR_REFERENCE).column("r_hand_x"))
    out = tmp_path / "imported"
    import_andydata([csv_root / "datasetGoals"], out, test_last=10)
    _assert_same_demonstrations(generated / "goals", out)
    everything_train = import_andydata([csv_root], tmp_path / "all_train")
    assert {p.parts[-3] for p in everything_train} == {"train"}
    as_test = import_andydata([csv_root], tmp_path / "all_test", split="test")
    assert sorted(p.name for p in as_test)[:2] == ["0.mcap", "1.mcap"] and len(as_test) == 17
    assert {p.parts[-3] for p in as_test} == {"test"}


def test_andydata_degrees(generated: Path, tmp_path: Path) -> None:
    logs = sorted((generated / "goals" / "train").rglob("*.mcap"))
    write_andydata_layout(logs, tmp_path / "deg", degrees=True)
    posture = read_numeric_csv(tmp_path / "deg" / "datasetGoals" / "reach_bottle_table" / "1.csv",
                               11)
    original = LogReader(logs[0]).columns(OPERATOR_REFERENCE)
    np.testing.assert_allclose(posture, np.rad2deg(original.select(POSTURE_CHANNELS)))
    [first_in_degrees] = [d for d in read_andydata([tmp_path / "deg"], degrees=True)
                          if d.number == 1]
    np.testing.assert_allclose(first_in_degrees.values, original.values, rtol=0, atol=1e-12)
    [first_as_radians] = [d for d in read_andydata([tmp_path / "deg"]) if d.number == 1]
    column = REFERENCE_CHANNELS.index("torso_pitch")
    np.testing.assert_allclose(first_as_radians.values[:, column],
                               np.rad2deg(original.values[:, column]))


def _write_demo(folder: Path, number: int, rows: int, rng: np.random.Generator,
                com_columns: int = 2) -> dict[str, np.ndarray]:
    tables = {"": rng.normal(size=(rows, 11)), "p": rng.normal(size=(rows, 7)),
              "c": rng.normal(size=(rows, com_columns))}
    for prefix, table in tables.items():
        write_numeric_csv(folder / f"{prefix}{number}.csv", table)
    return tables


def test_andydata_column_layout(tmp_path: Path) -> None:
    """The documented layout, written by hand: N.csv postures, pN.csv waist and hands, cN.csv."""
    rng = np.random.default_rng(3)
    task = tmp_path / "datasetMultipleTasks" / "PickBoxLow"
    tables = _write_demo(task, 4, 30, rng, com_columns=3)
    _write_demo(task, 12, 25, rng)
    demos = read_andydata([tmp_path], rate_hz=50)
    assert [(d.task, d.number, len(d.values)) for d in demos] == [("pick_box_low", 4, 30),
                                                                  ("pick_box_low", 12, 25)]
    values = dict(zip(REFERENCE_CHANNELS, demos[0].values.T, strict=True))
    for i, name in enumerate(POSTURE_CHANNELS):
        np.testing.assert_array_equal(values[name], tables[""][:, i])
    for i, name in enumerate(CARTESIAN_COLUMNS):
        np.testing.assert_array_equal(values[name], tables["p"][:, i])
    np.testing.assert_array_equal(values["com_x"], tables["c"][:, 0])
    np.testing.assert_array_equal(values["com_y"], tables["c"][:, 1])
    np.testing.assert_array_equal(demos[0].stamps_ns, np.arange(30) * 20_000_000)
    written = import_andydata([tmp_path / "datasetMultipleTasks"], tmp_path / "out", rate_hz=50)
    assert [p.relative_to(tmp_path / "out").as_posix() for p in written] == [
        "train/pick_box_low/0.mcap", "train/pick_box_low/1.mcap"]
    [demo, _] = load_demonstrations([tmp_path / "out"])
    assert demo.task == "pick_box_low" and demo.metadata["rate_hz"] == "50"
    np.testing.assert_array_equal(demo.values, demos[0].values)


@pytest.mark.parametrize("name,expected", [("PickBoxLow", "pick_box_low"),
                                           ("reach_bottle_table", "reach_bottle_table"),
                                           ("Bottle Table-2", "bottle_table_2")])
def test_task_labels(name: str, expected: str) -> None:
    assert task_label(name) == expected


def _break(task: Path, bad: str) -> str:
    """Damage a valid task folder (demonstrations 1 and 2) in one way; the expected message."""
    if bad == "wrong-columns":
        (task / "p2.csv").write_text("1,2,3,4,5,6\n1,2,3,4,5,6\n")
        return "row 1 has 6 columns, expected 7"
    if bad == "ragged":
        lines = (task / "2.csv").read_text().splitlines()
        lines[3] += ",0.5"
        (task / "2.csv").write_text("\n".join(lines) + "\n")
        return "row 4 has 12 columns, the rows above have 11"
    if bad == "not-numeric":
        lines = (task / "c2.csv").read_text().splitlines()
        lines[2] = "0.1,abc"
        (task / "c2.csv").write_text("\n".join(lines) + "\n")
        return "row 3, column 2: 'abc' is not a number"
    if bad == "nan":
        (task / "c2.csv").write_text("0.1,0.2\nnan,0.2\n")
        return "row 2, column 1: 'nan' is not a finite number"
    if bad == "empty-file":
        (task / "2.csv").write_text("")
        return "2.csv is empty"
    if bad == "missing-file":
        (task / "c2.csv").unlink()
        return "demonstration 2 lacks c2.csv"
    if bad == "row-counts":
        (task / "c2.csv").write_text("0.1,0.2\n0.1,0.2\n")
        return "must be equal"
    if bad == "empty-task-folder":
        for path in task.iterdir():
            path.unlink()
        return "no demonstrations"
    raise AssertionError(bad)


BAD_CSV = ["wrong-columns", "ragged", "not-numeric", "nan", "empty-file", "missing-file",
           "row-counts", "empty-task-folder"]


@pytest.mark.parametrize("bad", BAD_CSV)
def test_andydata_bad_files_raise_and_write_nothing(tmp_path: Path, bad: str) -> None:
    rng = np.random.default_rng(0)
    dataset = tmp_path / "datasetGoals"
    _write_demo(dataset / "AaaFirstTask", 1, 20, rng)  # read (fine) before the broken one
    for number in (1, 2):
        _write_demo(dataset / "BottleTable", number, 20, rng)
    message = _break(dataset / "BottleTable", bad)
    out = tmp_path / "out"
    with pytest.raises(ImportFormatError, match=message.replace("(", r"\(")) as error:
        import_andydata([dataset], out)
    assert "\n" not in str(error.value)
    assert _outputs(out) == []
    _assert_one_line_error(_run("import", "andydata", dataset, "--out", out))
    assert _outputs(out) == []


@pytest.mark.parametrize("bad", ["missing-folder", "a-file", "empty-folder", "unknown-name",
                                 "unknown-inner", "no-tasks"])
def test_andydata_bad_folders(tmp_path: Path, bad: str) -> None:
    source = tmp_path / "source"
    if bad == "a-file":
        source.write_text("1,2\n")
    elif bad == "empty-folder":
        source.mkdir()
    elif bad == "unknown-name":
        source = tmp_path / "datasetWalking"
        (source / "Walk").mkdir(parents=True)
    elif bad == "unknown-inner":
        (source / "datasetGoals" / "BottleTable").mkdir(parents=True)
        (source / "datasetWalking").mkdir()
    elif bad == "no-tasks":
        source = tmp_path / "datasetGoals"
        source.mkdir()
    with pytest.raises(ImportFormatError):
        import_andydata([source], tmp_path / "out")
    result = _run("import", "andydata", source, "--out", tmp_path / "out")
    _assert_one_line_error(result)
    if bad in ("unknown-name", "unknown-inner"):
        assert "unknown dataset folder 'datasetWalking'" in result.stderr
    assert not (tmp_path / "out").exists()


def test_andydata_bad_options(tmp_path: Path) -> None:
    with pytest.raises(ConfigError):
        read_andydata([tmp_path], split="validation")
    with pytest.raises(ConfigError):
        read_andydata([tmp_path], rate_hz=0)
    result = _run("import", "andydata", tmp_path, "--out", tmp_path / "o", "--rate", "-5")
    assert result.exit_code == 2 and "Traceback" not in result.output


def test_write_andydata_layout_needs_reference_logs(tmp_path: Path, generated: Path) -> None:
    with pytest.raises(TeleoplogError, match="dataset 'elsewhere'"):
        write_andydata_layout([next((generated / "goals").rglob("*.mcap"))], tmp_path,
                              dataset="elsewhere")


# -- Xsens -----------------------------------------------------------------------------
def _xsens_table(rows: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    positions = rng.normal(size=(rows, 23, 3))
    quaternions = rng.normal(size=(rows, 23, 4))
    quaternions /= np.linalg.norm(quaternions, axis=2, keepdims=True)
    table = np.concatenate([positions, quaternions * 180 / np.pi], axis=2).reshape(rows, 161)
    return table, positions, quaternions


def test_xsens_segments_as_tf(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    folder = tmp_path / "PutAsideBox"
    table, positions, quaternions = _xsens_table(40, rng)
    write_numeric_csv(folder / "p10.csv", table)
    write_numeric_csv(folder / "p2.csv", _xsens_table(12, rng)[0])
    result = _run("import", "xsens", folder / "p10.csv", folder / "p2.csv", "--out",
                  tmp_path / "out", "--rate", "50")
    assert result.exit_code == 0, result.output
    logs = _relative_logs(tmp_path / "out")
    assert [p.as_posix() for p in logs] == ["train/put_aside_box/0.mcap",
                                            "train/put_aside_box/1.mcap"]
    reader = LogReader(tmp_path / "out" / logs[1])  # p10 after p2
    assert reader.topic_type(OPERATOR_SEGMENTS) == "tf2_msgs/msg/TFMessage"
    columns = reader.columns(OPERATOR_SEGMENTS)
    np.testing.assert_array_equal(columns.stamps_ns, np.arange(40) * 20_000_000)
    np.testing.assert_array_equal(columns.log_times_ns, columns.stamps_ns)
    for k, segment in enumerate(XSENS_SEGMENTS):
        np.testing.assert_allclose(columns.select([f"{segment}.x", f"{segment}.y",
                                                   f"{segment}.z"]), positions[:, k])
        xyzw = columns.select([f"{segment}.q{a}" for a in "xyzw"])
        np.testing.assert_allclose(xyzw, quaternions[:, k][:, [1, 2, 3, 0]], atol=1e-12)
    [(_, _, first)] = list(reader.messages([OPERATOR_SEGMENTS], end_ns=0))
    assert {tf.header.frame_id for tf in first.transforms} == {"world"}
    assert [tf.child_frame_id for tf in first.transforms] == list(XSENS_SEGMENTS)
    info = reader.metadata()["demonstration"]
    assert (info["source"], info["rate_hz"], info["task"], info["repetition"]) == (
        "p10.csv", "50", "put_aside_box", "1")
    named = import_xsens([folder], tmp_path / "named", task="box", split="test")
    assert [p.relative_to(tmp_path / "named").as_posix() for p in named] == [
        "test/box/0.mcap", "test/box/1.mcap"]


@pytest.mark.skipif(not XSENS_DATA.is_dir(), reason=missing_reason(XSENS_DATA))
def test_xsens_real_recordings(tmp_path: Path) -> None:
    written = import_xsens([XSENS_DATA], tmp_path)
    assert len(written) == len(list(XSENS_DATA.glob("p*.csv")))
    raw = read_numeric_csv(XSENS_DATA / "p1.csv", 161)
    reader = LogReader(written[0])
    assert reader.metadata()["demonstration"]["source"] == "p1.csv"
    columns = reader.columns(OPERATOR_SEGMENTS)
    assert len(columns.values) == len(raw)
    np.testing.assert_array_equal(columns.select(["RightHand.x", "RightHand.y", "RightHand.z"]),
                                  raw[:, 70:73])
    np.testing.assert_array_equal(columns.select(["LeftHand.x", "LeftHand.y", "LeftHand.z"]),
                                  raw[:, 98:101])
    for segment in XSENS_SEGMENTS:
        norms = np.linalg.norm(columns.select([f"{segment}.q{a}" for a in "xyzw"]), axis=1)
        np.testing.assert_allclose(norms, 1.0, atol=1e-12)
    assert np.diff(columns.stamps_ns).tolist() == [TICK_NS] * (len(raw) - 1)
    with pytest.raises(ImportFormatError, match="66 columns, expected 161.*joint angles"):
        read_xsens_segments(XSENS_DATA / "1.csv")


@pytest.mark.parametrize("bad", ["columns", "not-numeric", "empty", "zero-quaternion",
                                 "missing", "folder-without-segments"])
def test_xsens_bad_inputs(tmp_path: Path, bad: str) -> None:
    rng = np.random.default_rng(2)
    good = tmp_path / "p1.csv"
    write_numeric_csv(good, _xsens_table(5, rng)[0])
    source = tmp_path / "p2.csv"
    table = _xsens_table(5, rng)[0]
    if bad == "columns":
        write_numeric_csv(source, table[:, :66])
    elif bad == "not-numeric":
        lines = np.array2string(table[0], separator=",", max_line_width=10**6)[1:-1]
        source.write_text(lines.replace(" ", "") + "\n" + "x," * 160 + "x\n")
    elif bad == "empty":
        source.write_text("\n")
    elif bad == "zero-quaternion":
        table[3, 3:7] = 0.0
        write_numeric_csv(source, table)
    elif bad == "missing":
        source = tmp_path / "p9.csv"
    elif bad == "folder-without-segments":
        source = tmp_path / "no_segments"
        source.mkdir()
        (source / "1.csv").write_text("1,2,3\n")
    out = tmp_path / "out"
    with pytest.raises(ImportFormatError) as error:
        import_xsens([good, source], out)
    assert "\n" not in str(error.value)
    assert _outputs(out) == []  # the good file before it was not written either
    _assert_one_line_error(_run("import", "xsens", good, source, "--out", out))
    assert _outputs(out) == []


# -- ROS bags --------------------------------------------------------------------------
ROS2 = get_typestore(Stores.ROS2_HUMBLE)


def _ros1_typestore():
    """ROS 1 Noetic types; tf2_msgs is not among rosbags' stock ones, so it is added."""
    store = get_typestore(Stores.ROS1_NOETIC)
    store.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms",
                                      "tf2_msgs/msg/TFMessage"))
    return store


ROS1 = _ros1_typestore()
JOINTS = ("b_joint", "a_joint", "c_joint")


def _header(store, stamp_ns: int, frame_id: str = ""):
    types = store.types
    fields = {"stamp": types["builtin_interfaces/msg/Time"](sec=stamp_ns // NS_PER_S,
                                                             nanosec=stamp_ns % NS_PER_S),
              "frame_id": frame_id}
    if "seq" in types["std_msgs/msg/Header"].__dataclass_fields__:
        fields["seq"] = 0
    return types["std_msgs/msg/Header"](**fields)


def _joint_state(store, stamp_ns: int, names, position, velocity=()):
    return store.types["sensor_msgs/msg/JointState"](
        header=_header(store, stamp_ns, "base"), name=list(names),
        position=np.array(position, float), velocity=np.array(velocity, float),
        effort=np.array([], float))


def _tf(store, stamp_ns: int, frames: dict[str, tuple[float, float, float]]):
    types = store.types
    transforms = [types["geometry_msgs/msg/TransformStamped"](
        header=_header(store, stamp_ns, "world"), child_frame_id=child,
        transform=types["geometry_msgs/msg/Transform"](
            translation=types["geometry_msgs/msg/Vector3"](x=x, y=y, z=z),
            rotation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.6, w=0.8)))
        for child, (x, y, z) in frames.items()]
    return types["tf2_msgs/msg/TFMessage"](transforms=transforms)


def _bag_messages(count: int = 20, partial_joints: bool = False, second_joint_topic: bool = False):
    """(topic, type, message factory(store), bag time) rows: joints reordered mid-way."""
    rows = []
    for i in range(count):
        stamp = 5 * NS_PER_S + i * TICK_NS
        names = JOINTS if i < count // 2 else tuple(reversed(JOINTS))
        position = [{"a_joint": i, "b_joint": 10 + i, "c_joint": -i}[n] for n in names]
        velocity = [0.5 * p for p in position]
        if partial_joints and i == 7:
            names, position, velocity = names[:2], position[:2], velocity[:2]
        rows.append(("/joint_states", "sensor_msgs/msg/JointState",
                     lambda s, st=stamp, n=names, p=position, v=velocity:
                     _joint_state(s, st, n, p, v), stamp + 1_000_000))
        if second_joint_topic:
            rows.append(("/hand/joint_states", "sensor_msgs/msg/JointState",
                         lambda s, st=stamp: _joint_state(s, st, ["thumb"], [0.1]),
                         stamp + 2_000_000))
        if i % 5 == 0:
            rows.append(("/tf", "tf2_msgs/msg/TFMessage",
                         lambda s, st=stamp, k=i: _tf(s, st, {"r_hand": (k, 0.0, 1.0),
                                                              "l_hand": (0.0, k, 1.0)}),
                         stamp + 3_000_000))
    rows.append(("/tf_static", "tf2_msgs/msg/TFMessage",
                 lambda s: _tf(s, 5 * NS_PER_S, {"head": (0.0, 0.0, 1.5)}), 5 * NS_PER_S))
    rows.append(("/chatter", "std_msgs/msg/String",
                 lambda s: s.types["std_msgs/msg/String"](data="hello"), 6 * NS_PER_S))
    return rows


def _write_bag(path: Path, version: int, storage: str = "sqlite3", **options) -> Path:
    rows = _bag_messages(**options)
    if version == 1:
        with Rosbag1Writer(path) as writer:
            connections = {}
            for topic, msgtype, _, _ in rows:
                if topic not in connections:
                    connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS1)
            for topic, msgtype, make, time in sorted(rows, key=lambda r: r[3]):
                writer.write(connections[topic], time, ROS1.serialize_ros1(make(ROS1), msgtype))
        return path
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Rosbag2Writer(path, version=9, storage_plugin=plugin) as writer:
        connections = {}
        for topic, msgtype, _, _ in rows:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS2)
        for topic, msgtype, make, time in sorted(rows, key=lambda r: r[3]):
            writer.write(connections[topic], time, ROS2.serialize_cdr(make(ROS2), msgtype))
    return path


@pytest.mark.parametrize("version,storage", [(1, ""), (2, "sqlite3"), (2, "mcap")],
                         ids=["ros1", "ros2-sqlite3", "ros2-mcap"])
def test_rosbag_joint_states_and_tf(tmp_path: Path, version: int, storage: str) -> None:
    bag = _write_bag(tmp_path / ("session.bag" if version == 1 else "session"), version, storage)
    result = _run("import", "rosbag", bag, "--out", tmp_path / "out")
    assert result.exit_code == 0, result.output
    [log] = _relative_logs(tmp_path / "out")
    assert log.as_posix() == "train/session/0.mcap"
    reader = LogReader(tmp_path / "out" / log)
    assert set(reader.topics()) == {ROBOT_JOINT_STATES, TF, "/tf_static"}
    joints = reader.columns(ROBOT_JOINT_STATES)
    assert joints.names == JOINTS  # the first message's order, kept after it changes
    steps = np.arange(20, dtype=float)
    np.testing.assert_array_equal(joints.values, np.stack([10 + steps, steps, -steps], axis=1))
    np.testing.assert_array_equal(reader.columns(ROBOT_JOINT_STATES, "velocity").values,
                                  0.5 * joints.values)
    stamps = 5 * NS_PER_S + np.arange(20) * TICK_NS
    np.testing.assert_array_equal(joints.stamps_ns, stamps)
    np.testing.assert_array_equal(joints.log_times_ns, stamps + 1_000_000)
    [(_, _, first)] = list(reader.messages([ROBOT_JOINT_STATES], end_ns=int(stamps[0] + 1e6)))
    assert first.header.frame_id == "base"
    tf = reader.columns(TF)
    np.testing.assert_array_equal(tf.column("r_hand.x"), [0, 5, 10, 15])
    np.testing.assert_array_equal(tf.column("l_hand.qz"), [0.6] * 4)
    np.testing.assert_array_equal(tf.log_times_ns, stamps[::5] + 3_000_000)
    assert reader.columns("/tf_static").column("head.z").tolist() == [1.5]
    info = reader.metadata()["demonstration"]
    assert info["ros_version"] == str(version) and info["task"] == "session"
    assert reader.metadata_value("joints", "names") == list(JOINTS)


def test_rosbag_joint_selection_and_topics(tmp_path: Path) -> None:
    bag = _write_bag(tmp_path / "two.bag", 1, second_joint_topic=True, partial_joints=True)
    with pytest.raises(ImportFormatError, match="several JointState topics"):
        import_rosbag([bag], tmp_path / "a")
    with pytest.raises(ImportFormatError, match="message 7 lacks c_joint"):
        import_rosbag([bag], tmp_path / "b", joint_topic="/joint_states")
    [path] = import_rosbag([bag], tmp_path / "c", joint_topic="/joint_states",
                           joints=["a_joint", "b_joint"], task="Pick", split="test")
    assert path.relative_to(tmp_path / "c").as_posix() == "test/pick/0.mcap"
    joints = LogReader(path).columns(ROBOT_JOINT_STATES)
    assert joints.names == ("a_joint", "b_joint")
    np.testing.assert_array_equal(joints.values[:, 1] - joints.values[:, 0], np.full(20, 10.0))
    [hand] = import_rosbag([bag], tmp_path / "d", joint_topic="/hand/joint_states")
    assert LogReader(hand).columns(ROBOT_JOINT_STATES).names == ("thumb",)
    with pytest.raises(ImportFormatError, match="no JointState topic '/nope'"):
        import_rosbag([bag], tmp_path / "e", joint_topic="/nope")
    with pytest.raises(ImportFormatError, match="lacks zzz"):
        import_rosbag([bag], tmp_path / "f", joint_topic="/joint_states", joints=["zzz"])
    for failed in "abef":
        assert _outputs(tmp_path / failed) == []  # no partial file left behind


@pytest.mark.parametrize("bad", ["text-file", "missing", "empty-folder", "csv", "no-topics"])
def test_rosbag_bad_inputs(tmp_path: Path, bad: str) -> None:
    source = tmp_path / "input.bag"
    if bad == "text-file":
        source.write_text("not a bag at all\n")
    elif bad == "empty-folder":
        source = tmp_path / "empty"
        source.mkdir()
    elif bad == "csv":
        source = tmp_path / "data.csv"
        source.write_text("1,2,3\n")
    elif bad == "no-topics":
        with Rosbag1Writer(source) as writer:
            connection = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=ROS1)
            writer.write(connection, 1, ROS1.serialize_ros1(
                ROS1.types["std_msgs/msg/String"](data="hi"), "std_msgs/msg/String"))
    out = tmp_path / "out"
    with pytest.raises(ImportFormatError) as error:
        import_rosbag([source], out)
    assert "\n" not in str(error.value)
    _assert_one_line_error(_run("import", "rosbag", source, "--out", out))
    assert _outputs(out) == []


def test_rosbag_several_bags_numbered_per_task(tmp_path: Path) -> None:
    first = _write_bag(tmp_path / "one.bag", 1, count=6)
    second = _write_bag(tmp_path / "two", 2, count=8)
    shutil.copy(first, tmp_path / "three.bag")
    written = import_rosbag([first, second, tmp_path / "three.bag"], tmp_path / "out",
                            task="reach")
    assert [p.relative_to(tmp_path / "out").as_posix() for p in written] == [
        f"train/reach/{n}.mcap" for n in range(3)]
    counts = [LogReader(p).topics()[ROBOT_JOINT_STATES].count for p in written]
    assert counts == [6, 8, 6]
    inputs = LogReader(written[1]).metadata_value("provenance", "inputs")
    assert sorted(i["name"] for i in inputs) == ["metadata.yaml", "two.db3"]
