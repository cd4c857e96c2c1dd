"""Offline ProMP forecasts and Table S1 (prediction after observing part of a motion)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.motions import (
    BOTTLE_REACHING,
    BOX_HANDLING,
    load_test_motions,
    scenario_of,
)
from teleoplog.analysis.portions import portion_errors
from teleoplog.analysis.render.markdown import markdown_table_s1
from teleoplog.analysis.render.text import format_table_s1
from teleoplog.analysis.tables import TABLE_S1_PORTIONS as PORTIONS
from teleoplog.analysis.tables import table_s1
from teleoplog.errors import ConfigError
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp.model import ProMPModel

RIGHT_HAND = ("r_hand_x", "r_hand_y", "r_hand_z")


def _hand_columns(model):
    return [model.channels.index(c) for c in RIGHT_HAND]


def test_scenarios_follow_the_paper():
    assert scenario_of("reach_bottle_table") == BOTTLE_REACHING
    assert scenario_of("pick_low") == scenario_of("place_person") == BOX_HANDLING
    assert scenario_of("wave") == "wave"


def test_conditioning_on_the_whole_motion_reproduces_it(multiple_tasks):
    model, motions = multiple_tasks
    forecaster = ProMPForecaster(model)
    hands = _hand_columns(model)
    fitted, prior = [], []
    for motion in motions[::4]:
        t_s, values = motion.segment()
        index = forecaster.task_index(motion.task)
        forecast = forecaster.forecast(t_s, values, t_s, task_index=index)
        fitted.append(np.sqrt(np.mean((forecast.values - values) ** 2, axis=0))[hands])
        prior.append(np.sqrt(np.mean((forecaster.prior(index, t_s) - values) ** 2,
                                     axis=0))[hands])
    fitted, prior = np.array(fitted), np.array(prior)
    assert fitted.mean() < 0.003
    assert np.all(fitted.mean(axis=1) < prior.mean(axis=1))


def test_running_distances_end_at_the_distances_of_all_observations(multiple_tasks):
    model, motions = multiple_tasks
    forecaster = ProMPForecaster(model)
    t_s, values = motions[0].segment()
    running = forecaster.prefix_distances(t_s, values)
    assert running.shape == (len(t_s), len(model.tasks))
    assert np.allclose(running[-1], forecaster.distances(t_s, values))
    assert np.allclose(running[9], forecaster.distances(t_s[:10], values[:10]))


def test_an_unknown_task_and_no_observation_are_errors(multiple_tasks):
    model, motions = multiple_tasks
    forecaster = ProMPForecaster(model)
    with pytest.raises(Exception, match="no task"):
        forecaster.task_index("juggling")
    with pytest.raises(ConfigError):
        forecaster.forecast(np.zeros(0), np.zeros((0, len(model.channels))), np.zeros(3))


def _mean_rms(per_motion, portion, columns):
    return np.mean([[e.rms[c] for c in columns] for errors in per_motion for e in errors
                    if e.portion == portion], axis=0)


def test_table_s1_conditioning_improves_on_the_mean(multiple_tasks, tidy_sample_logs,
                                                     trained_on):
    model, motions = multiple_tasks
    forecaster = ProMPForecaster(model)
    per_motion = [portion_errors(m, forecaster) for m in motions]
    assert all(errors[0].portion == "no_obs" and errors[0].correct for errors in per_motion)
    hands = [model.channels.index(c) for c in model.channels if "hand" in c]
    half, no_obs = _mean_rms(per_motion, "half", hands), _mean_rms(per_motion, "no_obs", hands)
    # With the operators' spread (issue 20) the hands' x and y, and the hands as a whole,
    # improve after half of the motion; z (lifting, lowering: the mid-motion excursion,
    # which varies apart from the goal) does not always.
    xy = [i for i, c in enumerate(c for c in model.channels if "hand" in c) if c[-1] != "z"]
    assert np.all(half[xy] < no_obs[xy]) and half.mean() < 0.9 * no_obs.mean()
    # On the tidy generator, every hand coordinate does.
    tidy_model = ProMPModel.load(trained_on(tidy_sample_logs, "multiple-tasks"))
    tidy_motions, _ = load_test_motions([tidy_sample_logs / "multiple-tasks" / "test"],
                                        tidy_model.channels, tidy_model.segmentation)
    tidy = [portion_errors(m, ProMPForecaster(tidy_model)) for m in tidy_motions]
    assert np.all(_mean_rms(tidy, "half", hands) < _mean_rms(tidy, "no_obs", hands))
    rows = [{e.portion: dict(zip(model.channels, e.rms.tolist(), strict=True)) for e in errs}
            for errs in per_motion]
    table = table_s1(rows, model.channels)
    assert set(table) == set(model.channels)
    assert set(PORTIONS) <= set(table["r_hand_x"])
    assert table["r_hand_x"]["unit"] == "m" and table["r_elbow"]["unit"] == "rad"
    assert table["r_hand_x"]["half"]["n"] == len(motions)
    text = format_table_s1(table, "Table S1")
    assert "1/2 motion" in text and "r_hand_x" in text and "cm" in text
    assert markdown_table_s1(table).count("\n") == len(model.channels) + 1


@pytest.mark.parametrize("variability", ["tidy", "human"])
@pytest.mark.parametrize("dataset", ["obstacles", "goals"])
def test_prediction_follows_the_operators_own_way(dataset, variability, sample_logs,
                                                  tidy_sample_logs, trained_on):
    """Fig. S3/S4: after half of the motion, below following the learned mean."""
    logs = tidy_sample_logs if variability == "tidy" else sample_logs
    model = ProMPModel.load(trained_on(logs, dataset))
    motions, _ = load_test_motions([logs / dataset / "test"], model.channels,
                                   model.segmentation)
    forecaster = ProMPForecaster(model)
    per_motion = [portion_errors(m, forecaster) for m in motions]
    hands = _hand_columns(model)
    half, mean = _mean_rms(per_motion, "half", hands), _mean_rms(per_motion, "no_obs", hands)
    # Measured on the tidy generator: 0.54 (Obstacles) of the mean-following error; the
    # detours are a small part of each motion. With the operators' spread (issue 20) the
    # spread dominates and the gain is smaller (0.62 Obstacles, 0.79 Goals), and r_hand_y
    # after half of the motion is worse than the mean (5.4 against 5.1 cm, Obstacles): with
    # 6-7 demonstrations the learned covariance ties the mid-motion to the end wrongly, as
    # on the real recordings (docs/predictor.md, "On real motion").
    assert half.mean() < (0.6 if variability == "tidy" else 0.9) * mean.mean()
    if variability == "tidy":
        assert np.all(half < mean)


def test_other_alpha_modes_forecast_too(multiple_tasks):
    model, motions = multiple_tasks
    for mode in ("discrete", "continuous"):
        forecaster = ProMPForecaster(model, PredictorConfig(alpha_mode=mode))
        errors = portion_errors(motions[0], forecaster)
        assert [e.portion for e in errors] == list(PORTIONS)
        assert all(np.all(np.isfinite(e.rms)) for e in errors)


def test_a_task_the_model_does_not_know_has_no_mean_to_follow(sample_logs, multiple_tasks):
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp.training import train_model

    train = sample_logs / "multiple-tasks" / "train"
    model = train_model(load_demonstrations([train / "pick_low", train / "pick_mid"]))
    _, motions = multiple_tasks
    bottle = next(m for m in motions if m.task.startswith("reach"))
    errors = portion_errors(bottle, ProMPForecaster(model))
    assert "no_obs" not in [e.portion for e in errors]
    assert errors and not any(e.correct for e in errors)
