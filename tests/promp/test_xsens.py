"""Real motion (optional): hands of the Xsens "put aside box" recordings, if present.

Train on p1-p5, test on p6: conditioned on everything observed up to t (Appendix IV-H),
the ProMP predicts the hands 1 s ahead better than the delayed signal y(t) does.
"""

import numpy as np
import pytest

from teleoplog.data.shared import XSENS_RECORDINGS, missing_reason, shared_path
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp import ChannelwisePosterior, Demonstration, detect_motion, train_model
from teleoplog.promp.time_modulation import covariance_factors, likelihood_alpha

DATA = shared_path(XSENS_RECORDINGS)
CHANNELS = ("r_hand_x", "r_hand_y", "r_hand_z", "l_hand_x", "l_hand_y", "l_hand_z")
RIGHT_HAND, LEFT_HAND = slice(70, 73), slice(98, 101)   # 0-based columns (README)

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason=missing_reason(DATA))


def _load(i: int) -> Demonstration:
    data = np.loadtxt(DATA / f"p{i}.csv", delimiter=",")
    values = np.concatenate([data[:, RIGHT_HAND], data[:, LEFT_HAND]], axis=1)
    stamps = np.arange(len(values), dtype=np.int64) * 10_000_000   # 100 Hz
    return Demonstration(stamps, values, CHANNELS, "put_aside_box", f"p{i}.csv")


def test_promp_beats_delayed_one_second_ahead_on_a_held_out_recording():
    model = train_model([_load(i) for i in range(1, 6)])
    demo = _load(6)
    task = model.tasks[0]
    noise = np.full(len(CHANNELS), PredictorConfig().cartesian_noise_std ** 2)
    onset, _ = detect_motion(demo.stamps_ns, demo.values, CHANNELS, model.segmentation)
    t_s = (demo.stamps_ns - demo.stamps_ns[onset]) / 1e9
    ahead = 100  # samples: 1 s
    promp_errors, delayed_errors = [], []
    for k in range(onset + 50, len(t_s) - ahead, 5):
        seen = slice(onset, k + 1)
        alpha = likelihood_alpha(task.alphas, t_s[seen], demo.values[seen], task.weight_mean,
                                 covariance_factors(task.weight_cov), task.mean_duration_s,
                                 model.basis, noise)
        posterior = ChannelwisePosterior(task.weight_mean, task.weight_cov, noise)
        phases = np.clip(alpha * t_s[seen] / task.mean_duration_s, 0, 1)
        posterior.condition_batch(model.basis(phases), demo.values[seen])
        phase = min(alpha * t_s[k + ahead] / task.mean_duration_s, 1.0)
        predicted = posterior.mean_at(model.basis(phase))
        promp_errors.append(np.abs(predicted - demo.values[k + ahead]).mean())
        delayed_errors.append(np.abs(demo.values[k] - demo.values[k + ahead]).mean())
    assert np.mean(promp_errors) < 0.7 * np.mean(delayed_errors)


def test_a_held_out_recording_ends_on_the_operators_last_pose():
    """The recordings stop while the hands still move (no rest to see). Leaving p3 out, the
    predictor is still predicting when its stream stops; once the stream is silent the
    reference comes back to the last observation instead of staying on the learned end of
    the motion (6 cm away before the fix; found on leave-one-out replays of these data)."""
    from synthetic_promp import replay

    from teleoplog.predict.factory import make_predictor
    from teleoplog.timebase import NS_PER_S

    model = train_model([_load(i) for i in (1, 2, 4, 5, 6)])
    demo = _load(3)
    tau = 3 * NS_PER_S // 4
    result = replay(make_predictor("promp", model), demo, tau, tau, extra_s=2.0)
    stopped = int(np.searchsorted(result.ticks_ns, demo.stamps_ns[-1] + tau))
    assert result.outputs[stopped].mode == "prescient"
    last = result.outputs[-1]
    assert last.mode != "prescient"
    np.testing.assert_array_equal(last.reference, demo.values[-1])
