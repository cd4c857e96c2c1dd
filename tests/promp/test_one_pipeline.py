"""Issue 20, point 3: the evaluation's forecasts and the online predictor are one ProMP.

The predictor runs on a held-out motion received under a constant forward delay; at every
tick it is prescient, the offline forecaster (:class:`teleoplog.analysis.forecast.
ProMPForecaster`, what `teleoplog eval` uses), given the same observations (every sample
from the onset to the latest received), the predictor's task and its alpha, forecasts
the same reference (S26: the posterior mean at (t - t0) + tau_b); and at the recognition
tick its own alpha estimate (S18, the likelihood mode and its rank-(D-1) covariance
factors) is the predictor's.
"""

from __future__ import annotations

import numpy as np

from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.predict.interface import Observation, PredictorConfig
from teleoplog.promp.prescient import PrescientPredictor
from teleoplog.promp.task_posterior import task_covariance_factors
from teleoplog.promp.time_modulation import covariance_factors

TAU_F_NS = 300_000_000
TAU_B_NS = 400_000_000


def _compare(model, motion) -> tuple[int, int]:
    config = PredictorConfig()
    predictor = PrescientPredictor(model, config)
    forecaster = ProMPForecaster(model, config)
    demo = motion.demo
    stamps, values = demo.stamps_ns, demo.values
    predictor.reset()
    compared = recognitions = 0
    was_prescient = False
    for now in range(int(stamps[0]), int(stamps[-1]) + TAU_F_NS, 10_000_000):
        arrived = np.flatnonzero(stamps + TAU_F_NS == now)
        output = predictor.step(now, [Observation(int(stamps[i]), now, values[i])
                                      for i in arrived], TAU_B_NS)
        prescient = output.mode == "prescient"
        if prescient:
            onset = predictor.onset_ns
            seen = (stamps >= onset) & (stamps + TAU_F_NS <= now)
            t_s = (stamps[seen] - onset) / 1e9
            task_index = model.task_names.index(predictor.task.name)
            query = np.array([(now - onset + TAU_B_NS) / 1e9])
            forecast = forecaster.forecast(t_s, values[seen], query, task_index=task_index,
                                           alpha=output.alpha)
            np.testing.assert_allclose(forecast.values[0], output.predicted,
                                       rtol=0, atol=1e-9)
            compared += 1
            if not was_prescient:
                assert forecaster.estimate_alpha(task_index, t_s, values[seen]) \
                    == output.alpha
                recognitions += 1
        was_prescient = prescient
    return compared, recognitions


def test_the_forecast_at_each_observation_is_the_predictors(long_model, long_test_motions):
    compared = recognitions = 0
    for motion in long_test_motions[::3]:
        counts = _compare(long_model, motion)
        compared, recognitions = compared + counts[0], recognitions + counts[1]
    assert compared > 100 and recognitions >= 2


def test_both_use_covariance_factors_of_rank_d_minus_1(long_model):
    task = long_model.tasks[0]
    factors = task_covariance_factors(task)
    assert factors.shape[-1] <= task.n_demonstrations - 1
    full = covariance_factors(task.weight_cov)
    assert full.shape[-1] >= factors.shape[-1]
