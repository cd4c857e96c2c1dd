"""Issue 20, point 2: the predictor on real motion (leave-one-out over the Xsens recordings).

Both properties are NOT met yet and are marked as strict expected failures, so that the
day they hold the marks must go (docs/predictor.md, "On real motion", has the diagnosis):

- Table S1 decreasing for every hand coordinate (no obs > recognition > 1/4 > 1/2) with
  the 1/2-motion error at most half the no-observation error: r_hand_z and l_hand_z get
  worse after recognition and 1/4 of the motion (5.37 -> 5.95 -> 6.14 cm);
- "do no harm": compensated feedback never worse than delayed on any hand coordinate of
  any recording, as it is and with the final pose held 2.5 s: putaside/5 held is worse by
  1.7 mm on r_hand_z.
"""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.analysis.real_motion import table_s1 as leave_one_out_table_s1
from teleoplog.channels import HAND_CHANNELS
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig

pytestmark = pytest.mark.slow


@pytest.mark.xfail(strict=True, reason="issue 20 point 2: hand z gets worse after "
                                       "recognition on real motion (not fixed)")
def test_leave_one_out_table_s1_decreases_on_every_hand_coordinate(leave_one_out):
    table = leave_one_out_table_s1(leave_one_out)
    assert np.all(table["half"] < table["no_obs"])  # what does hold today
    bad = [c for i, c in enumerate(HAND_CHANNELS)
           if not (table["no_obs"][i] > table["recognition"][i] > table["quarter"][i]
                   > table["half"][i] and table["half"][i] <= table["no_obs"][i] / 2)]
    assert not bad, {p: np.round(v * 100, 2).tolist() for p, v in table.items()}


@pytest.mark.xfail(strict=True, reason="issue 20 point 2: compensation is worse than "
                                       "delayed by up to 1.7 mm on held final poses")
def test_compensation_never_worse_than_delayed_per_hand_coordinate(leave_one_out):
    worse = []
    for logs in (leave_one_out.references, leave_one_out.held):
        for log, model in zip(logs, leave_one_out.models, strict=True):
            rms = {p: replay_log(log, None, model, ReplayConfig(predictor=p))[1]["feedback_rms"]
                   for p in ("promp", "delayed")}
            excess = {c: rms["promp"][c] - rms["delayed"][c] for c in HAND_CHANNELS}
            worse += [f"{log.parent.name}/{log.stem} {c}: +{e * 1000:.2f} mm"
                      for c, e in excess.items() if e > 0]
    assert not worse, worse
