"""The predictor's state machine: one event per tick, every mode change in the table."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from synthetic_promp import UNSEEN_TASK, replay, synth_motion

from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import MODES, Mode, PredictorConfig
from teleoplog.promp.transitions import (
    TRANSITION_BY_EVENT,
    TRANSITIONS,
    Event,
    Situation,
    next_event,
)
from teleoplog.timebase import NS_PER_S

TAU = NS_PER_S // 2


def _situation(mode: Mode, **changes) -> Situation:
    calm = Situation(mode=mode, resting=False, pause_ns=0, moved=True, window_ns=0,
                     n_observations=0, diverged=False, silence_ns=0,
                     silence_limit_ns=NS_PER_S // 2, phase=0.5, since_refit_ns=0,
                     blending=False)
    return dataclasses.replace(calm, **changes)


def test_every_event_has_one_row_and_the_modes_keep_their_names():
    assert {t.event for t in TRANSITIONS} == set(Event)
    assert len(TRANSITION_BY_EVENT) == len(TRANSITIONS)
    assert MODES == ("idle", "delayed", "recognising", "prescient", "fallback")
    assert all(Mode(m).value == m for m in MODES)


@pytest.mark.parametrize(("mode", "changes", "event"), [
    (Mode.RECOGNISING, {}, None),
    (Mode.RECOGNISING, {"resting": True, "moved": False}, Event.TWITCH_ENDED),
    (Mode.RECOGNISING, {"resting": True, "pause_ns": 3 * NS_PER_S}, Event.TWITCH_ENDED),
    (Mode.RECOGNISING, {"resting": True, "window_ns": NS_PER_S, "n_observations": 50},
     Event.WINDOW_FULL),
    (Mode.RECOGNISING, {"window_ns": NS_PER_S // 2, "n_observations": 10}, Event.WINDOW_FULL),
    (Mode.RECOGNISING, {"window_ns": NS_PER_S // 2 - 1, "n_observations": 10}, None),
    (Mode.RECOGNISING, {"window_ns": NS_PER_S, "n_observations": 9}, None),
    (Mode.PRESCIENT, {}, None),
    (Mode.PRESCIENT, {"diverged": True, "silence_ns": NS_PER_S, "resting": True},
     Event.DIVERGED),
    (Mode.PRESCIENT, {"silence_ns": NS_PER_S, "resting": True, "phase": 1.0}, Event.SILENT),
    (Mode.PRESCIENT, {"silence_ns": NS_PER_S // 2}, None),
    (Mode.PRESCIENT, {"resting": True, "phase": 1.0}, Event.MOTION_ENDED),
    (Mode.PRESCIENT, {"resting": True, "pause_ns": 3 * NS_PER_S}, Event.MOTION_ENDED),
    (Mode.PRESCIENT, {"resting": True, "since_refit_ns": NS_PER_S}, Event.REFIT_DUE),
    (Mode.PRESCIENT, {"phase": 1.0, "since_refit_ns": NS_PER_S}, None),
    (Mode.DELAYED, {"blending": True}, None),
    (Mode.DELAYED, {}, Event.HANDED_BACK),
    (Mode.FALLBACK, {}, None),
    (Mode.FALLBACK, {"resting": True, "blending": True}, None),
    (Mode.FALLBACK, {"resting": True}, Event.FALLBACK_ENDED),
    (Mode.IDLE, {"resting": True, "diverged": True}, None),
])
def test_next_event_names_the_condition_that_holds(mode, changes, event):
    assert next_event(_situation(mode, **changes), PredictorConfig()) == event


def test_the_options_beyond_the_paper_turn_their_transitions_off():
    paper = PredictorConfig.paper()
    optional = {t.event: t.option for t in TRANSITIONS if t.option}
    assert optional == {Event.DIVERGED: "rescue_search", Event.SILENT: "silent_stream_hand_back",
                        Event.REFIT_DUE: "re_recognition"}
    assert not any(getattr(paper, option) for option in optional.values())
    silent = _situation(Mode.PRESCIENT, silence_ns=NS_PER_S)
    refit = _situation(Mode.PRESCIENT, since_refit_ns=NS_PER_S)
    assert next_event(silent, paper) is None
    assert next_event(refit, paper) is None
    # Without the rescue search a divergence still fires: S29 falls back at once.
    assert next_event(_situation(Mode.PRESCIENT, diverged=True), paper) is Event.DIVERGED


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_replayed_mode_changes_are_rows_of_the_table(trained_model, test_motions, preset):
    allowed = {(t.source.value, target.value) for t in TRANSITIONS for target in t.targets}
    predictor = make_predictor("promp", trained_model, PredictorConfig.preset(preset))
    motions = [*test_motions[::3], synth_motion("x", np.random.default_rng(5),
                                                shape=UNSEEN_TASK)]
    changes = set()
    for motion in motions:
        modes = [o.mode for o in replay(predictor, motion.demo, TAU, TAU).outputs]
        assert all(type(m) is str for m in modes)  # plain strings in the outputs
        changes |= {(a, b) for a, b in zip(modes, modes[1:], strict=False) if a != b}
    assert changes <= allowed
    assert {("idle", "recognising"), ("recognising", "prescient")} <= changes
    assert any(target == "fallback" for _, target in changes)


def test_without_the_rescue_search_a_divergence_falls_back_at_once(trained_model):
    motion = synth_motion("wave_left", np.random.default_rng(21), shape=UNSEEN_TASK)
    modes = {}
    for rescue in (True, False):
        predictor = make_predictor("promp", trained_model,
                                   PredictorConfig(rescue_search=rescue))
        modes[rescue] = [o.mode for o in replay(predictor, motion.demo, TAU, TAU).outputs]
    assert "fallback" in modes[False]
    assert modes[False].index("fallback") <= modes[True].index("fallback")
