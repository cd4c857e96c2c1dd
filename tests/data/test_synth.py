"""The synthetic demonstrations: layout, determinism, and the shape of real motions."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.channels import HAND_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.synth import DATASETS, dataset_specs, synthesize
from teleoplog.data.tasks import BOTTLE_TASKS, BOX_TASKS
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector


def test_multiple_tasks_has_the_papers_counts():
    specs = list(dataset_specs("multiple-tasks"))
    train = [s for s in specs if s.split == "train"]
    test = [s for s in specs if s.split == "test"]
    assert (len(train), len(test)) == (54, 41)
    bottle_test = [s for s in test if s.task in BOTTLE_TASKS]
    assert sum(s.obstacle != "none" for s in bottle_test) == 10  # 5 of 10 per primitive
    assert {s.task for s in specs} == set(BOTTLE_TASKS) | set(BOX_TASKS)


@pytest.mark.parametrize("dataset, train, test", [("obstacles", 6, 9), ("goals", 7, 10)])
def test_other_datasets_counts(dataset, train, test):
    specs = list(dataset_specs(dataset))
    assert sum(s.split == "train" for s in specs) == train
    assert sum(s.split == "test" for s in specs) == test


def test_obstacle_test_layouts_are_new():
    specs = list(dataset_specs("obstacles"))
    train = {s.obstacle for s in specs if s.split == "train"}
    test = {s.obstacle for s in specs if s.split == "test"}
    assert not train & test


def test_unknown_dataset_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown dataset"):
        list(dataset_specs("nope"))


def test_same_seed_same_values_other_seed_differs():
    spec = next(iter(dataset_specs("multiple-tasks")))
    a, b, c = synthesize(spec, 0), synthesize(spec, 0), synthesize(spec, 1)
    assert np.array_equal(a.values, b.values)
    assert a.values.shape != c.values.shape or not np.array_equal(a.values, c.values)


@pytest.mark.parametrize("dataset", DATASETS)
def test_motions_rest_then_move_smoothly(dataset):
    hands = [REFERENCE_CHANNELS.index(c) for c in HAND_CHANNELS]
    for spec in dataset_specs(dataset):
        demo = synthesize(spec, 0)
        assert demo.values.shape[1] == len(REFERENCE_CHANNELS)
        assert np.all(np.diff(demo.stamps_ns) == 10_000_000)
        nominal = spec.shape.duration_s
        assert 0.85 * nominal - 1e-9 <= demo.motion_duration_s <= 1.15 * nominal + 1e-9
        onset = int(demo.onset_s * 100)
        rest = demo.values[: onset - 5, hands]
        assert np.ptp(rest, axis=0).max() < 0.01, "the hands rest before the motion"
        speed = np.linalg.norm(np.diff(demo.values[:, hands[:3]], axis=0), axis=1) * 100
        smooth = np.convolve(speed, np.ones(25) / 25, mode="same")
        peak = int(np.argmax(smooth))
        assert onset < peak < onset + demo.motion_duration_s * 100, "one bell-shaped peak"
        assert np.all(np.isfinite(demo.values))


def test_motions_start_near_home_and_differ_between_repetitions():
    specs = [s for s in dataset_specs("multiple-tasks") if s.task == "reach_bottle_table"
             and s.split == "train"]
    finals = np.array([synthesize(s, 0).values[-1] for s in specs])
    start = synthesize(specs[0], 0).values[0]
    assert np.abs(start - home_vector()).max() < 0.05
    assert finals[:, REFERENCE_CHANNELS.index("r_hand_x")].std() > 0.002
