"""Fixtures of the viewer tests: real replay outputs (with and without IK) and their .rrd."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr

SAMPLES = Path(__file__).resolve().parents[2] / "sample_logs" / "multiple-tasks"
TEST_MOTION = SAMPLES / "test" / "pick_low" / "0.mcap"


class Recording:
    """A .rrd read back with rerun.chunk.RrdReader: rows of each entity, by component."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.reader = rr.chunk.RrdReader(path)
        self.chunks = self.reader.store().stream().to_chunks()
        self.by_entity: dict[str, list] = {}
        for chunk in self.chunks:
            self.by_entity.setdefault(chunk.entity_path, []).append(chunk)

    def entities(self, prefix: str = "/") -> list[str]:
        return sorted(p for p in self.by_entity if p.startswith(prefix))

    def components(self, entity: str) -> set[str]:
        return {name for chunk in self.by_entity.get(entity, [])
                for name in chunk.to_record_batch().schema.names}

    def static(self, entity: str, component: str) -> list:
        """Values of a static component (every static row)."""
        out = []
        for chunk in self.by_entity.get(entity, []):
            batch = chunk.to_record_batch()
            if chunk.is_static and component in batch.schema.names:
                out += batch.column(component).to_pylist()
        return out

    def temporal(self, entity: str, component: str,
                 timeline: str = "time") -> tuple[np.ndarray, list]:
        """(times sorted, values) of a temporal component over all the entity's chunks."""
        times, values = [], []
        for chunk in self.by_entity.get(entity, []):
            batch = chunk.to_record_batch()
            if chunk.is_static or component not in batch.schema.names:
                continue
            column = batch.column(timeline)
            if pa.types.is_duration(column.type) or pa.types.is_timestamp(column.type):
                column = column.cast(pa.int64())
            times += column.to_pylist()
            values += batch.column(component).to_pylist()
        order = np.argsort(np.asarray(times), kind="stable")
        return np.asarray(times, dtype=np.int64)[order], [values[i] for i in order]


@pytest.fixture(scope="session")
def read_rrd():
    """Read a .rrd back (a :class:`Recording`)."""
    return Recording


@pytest.fixture(scope="session")
def test_motion() -> Path:
    """A demonstration log (an operator stream, not a replay output)."""
    return TEST_MOTION


@pytest.fixture(scope="session")
def model_path(tmp_path_factory) -> Path:
    """A ProMP model trained on the sample demonstrations (all tasks, a fraction of a second)."""
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp.training import train_model

    paths = sorted((SAMPLES / "train").glob("*/*.mcap"))
    path = tmp_path_factory.mktemp("model") / "model.npz"
    train_model(load_demonstrations(paths)).save(path)
    return path


@pytest.fixture(scope="session")
def replay_ik(tmp_path_factory, model_path) -> Path:
    """A compensated replay with the whole-body IK: joint states, /tf, predictions."""
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    out = tmp_path_factory.mktemp("replay") / "pick_low_ik.mcap"
    replay_log(TEST_MOTION, out, model_path, ReplayConfig(seed=3))
    return out


@pytest.fixture(scope="session")
def replay_noik(tmp_path_factory) -> Path:
    """A replay without the IK (no joint states, no /tf), with the model-free predictor."""
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    out = tmp_path_factory.mktemp("replay") / "pick_low_noik.mcap"
    replay_log(TEST_MOTION, out, None, ReplayConfig(predictor="delayed", ik=False, seed=4))
    return out


@pytest.fixture(scope="session")
def rrd_ik(tmp_path_factory, replay_ik) -> Recording:
    from teleoplog.viz import write_rrd

    path = write_rrd(replay_ik, tmp_path_factory.mktemp("rrd") / "ik.rrd")
    return Recording(path)


@pytest.fixture(scope="session")
def reader_ik(replay_ik):
    from teleoplog.log import LogReader

    return LogReader(replay_ik)
