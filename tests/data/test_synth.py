"""The synthetic demonstrations: layout, determinism, and the shape of real motions."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.channels import HAND_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.synth import (
    DATASETS,
    dataset_specs,
    minimum_jerk,
    plan_timing,
    plan_waypoints,
    superpose,
    synthesize,
)
from teleoplog.data.tasks import BOTTLE_TASKS, BOX_TASKS, LEAD_M
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector
from teleoplog.promp.segmentation import SegmentationConfig, backward_speeds, detect_motion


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
def test_motions_rest_then_move_in_sub_movements(dataset):
    hands = [REFERENCE_CHANNELS.index(c) for c in HAND_CHANNELS]
    for spec in dataset_specs(dataset):
        demo = synthesize(spec, 0)
        assert demo.values.shape[1] == len(REFERENCE_CHANNELS)
        assert np.all(np.diff(demo.stamps_ns) == 10_000_000)
        assert np.all(np.isfinite(demo.values))
        nominal = spec.shape.duration_s
        assert 0.85 * nominal - 1e-9 <= demo.motion_duration_s <= 1.15 * nominal + 1e-9
        onset = int(demo.onset_s * 100)
        rest = demo.values[: onset - 5, hands]
        assert np.ptp(rest, axis=0).max() < 0.01, "the hands rest before the motion"
        speed = np.linalg.norm(np.diff(demo.values[:, hands[:3]], axis=0), axis=1) * 100
        smooth = np.convolve(speed, np.ones(25) / 25, mode="same")
        end = onset + int(demo.motion_duration_s * 100)
        peaks = [k for k in range(onset + 1, end - 1)
                 if smooth[k] >= smooth[k - 12:k + 13].max() and smooth[k] > 0.02]
        assert len(peaks) >= 2, "the hand moves in several sub-movements"
        first = peaks[0] - onset
        assert first < 0.15 * demo.motion_duration_s * 100, "a quick first sub-movement"
        assert 0.05 < smooth.max() < 0.3, "peak hand speeds like a scaled human's"


@pytest.mark.parametrize("variability", ["tidy", "human"])
def test_onsets_are_sharp_and_resting_hands_stay_below_the_onset_speed(variability):
    """The demo detects motions from 2 cm/s: the resting hands' 100-ms speed stays well
    below, and a motion passes it within 0.5 s of its start (tidy: every time; with the
    human spread, whose hands may first move little: 9 in 10, and all within 1 s)."""
    config = SegmentationConfig(speed_threshold=0.02)
    groups = config.groups(REFERENCE_CHANNELS)
    lags = []
    for spec in dataset_specs("multiple-tasks"):
        demo = synthesize(spec, 0, variability=variability)
        speeds = backward_speeds(demo.stamps_ns, demo.values, groups, config.velocity_window_ns)
        onset = int(demo.onset_s * 100)
        assert speeds[:onset].max() < 0.65 * config.speed_threshold
        detected, _ = detect_motion(demo.stamps_ns, demo.values, REFERENCE_CHANNELS, config)
        lags.append((detected - onset) / 100)
    lags = np.array(lags)
    assert np.all(lags > 0)
    if variability == "tidy":
        assert np.all(lags < 0.5)
    else:
        assert np.mean(lags < 0.5) >= 0.9 and np.all(lags < 1.0), np.sort(lags)[-5:]


def test_sub_movements_add_up_to_the_goal():
    rng = np.random.default_rng(3)
    plan = BOTTLE_TASKS["reach_bottle_table"].plan
    onsets, durations = plan_timing(plan, rng)
    assert onsets[0] == 0.0 and np.isclose(np.max(onsets + durations), 1.0)
    goal, via = rng.normal(0, 0.05, (2, len(REFERENCE_CHANNELS)))
    waypoints = plan_waypoints(plan, goal, via, rng, (goal, via))
    np.testing.assert_array_equal(waypoints[-1], goal)
    t = np.linspace(-0.5, 1.5, 401)
    path = superpose(t, onsets, durations, waypoints)
    np.testing.assert_allclose(path[t <= 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(path[t >= 1], np.tile(goal, ((t >= 1).sum(), 1)), atol=1e-12)
    lead = plan_waypoints(plan, goal, via, np.random.default_rng(0), (goal, via))[1]
    hand = [REFERENCE_CHANNELS.index(c) for c in ("r_hand_x", "r_hand_y", "r_hand_z")]
    other = [REFERENCE_CHANNELS.index(c) for c in ("l_hand_x", "l_hand_y", "l_hand_z")]
    farther = max(np.linalg.norm(lead[hand]), np.linalg.norm(lead[other]))
    assert abs(farther - LEAD_M) < 0.1 * LEAD_M, "the lead moves the hands LEAD_M"


def test_a_single_sub_movement_is_a_minimum_jerk():
    t = np.linspace(0.0, 1.0, 101)
    path = superpose(t, np.array([0.0]), np.array([1.0]), np.ones((1, 2)))
    np.testing.assert_allclose(path[:, 0], minimum_jerk(t))


def test_motions_start_near_home_and_differ_between_repetitions():
    specs = [s for s in dataset_specs("multiple-tasks") if s.task == "reach_bottle_table"
             and s.split == "train"]
    finals = np.array([synthesize(s, 0).values[-1] for s in specs])
    start = synthesize(specs[0], 0).values[0]
    assert np.abs(start - home_vector()).max() < 0.05
    assert finals[:, REFERENCE_CHANNELS.index("r_hand_x")].std() > 0.002
