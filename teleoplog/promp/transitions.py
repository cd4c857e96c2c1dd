"""The prescient predictor's state machine: its modes, the events, the transitions.

:class:`~teleoplog.predict.interface.Mode` is the mode; at every tick :func:`next_event` reads the
:class:`Situation` (what the observations so far say) and names the one event that fires,
and :class:`~teleoplog.promp.prescient.PrescientPredictor` carries out its action. Two
events come from a single observation instead (``ONSET``, ``EARLIER_ONSET``), and S29's
trigger (``Situation.diverged``) is set by the observation that leaves the learned
distribution. :data:`TRANSITIONS` lists every transition with its condition, its
equations and the option that enables it (the options are
:class:`~teleoplog.predict.interface.PredictorConfig` fields; the paper preset turns every one off).

====================  ================  =======================  ===========================
from                  event             to                       equations, option
====================  ================  =======================  ===========================
idle                  ONSET             recognising              S17 starts (speed > threshold)
recognising           EARLIER_ONSET     recognising              S17, S23 (t0 moves earlier)
recognising           TWITCH_ENDED      idle                     rest before any hand moved
recognising           WINDOW_FULL       prescient / fallback     S17, S18, S19-S23, S27; S29
prescient             DIVERGED          prescient / fallback     S29 (``rescue_search``)
prescient             SILENT            fallback                 S29 (``silent_stream_hand_back``)
prescient             MOTION_ENDED      delayed                  S29's blend to the delayed signal
prescient             REFIT_DUE         prescient                S17-S22 (``re_recognition``)
delayed               HANDED_BACK       idle                     the S29 blend is over
fallback              FALLBACK_ENDED    idle                     a rest, the S29 blend over
====================  ================  =======================  ===========================
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from teleoplog.predict.interface import (
    DELAYED,
    FALLBACK,
    PRESCIENT,
    RECOGNISING,
    Mode,
    PredictorConfig,
)


class Event(StrEnum):
    """What makes the predictor change (or re-check) its mode."""

    ONSET = "onset"
    """An observation's end-effector speed exceeds the onset threshold (S17 starts)."""
    EARLIER_ONSET = "earlier onset"
    """While recognising, a late observation reveals an earlier onset (S23's t0 moves)."""
    TWITCH_ENDED = "twitch ended"
    """Recognising: a rest before any end-effector moved ``min_motion_m``, or a pause of
    ``max_pause_ns``: no motion after all."""
    WINDOW_FULL = "window full"
    """Recognising: the observations span ``recognition_window_ns`` (at least
    ``min_recognition_observations``): recognise (S17), estimate alpha (S18), condition
    (S19-S23), blend in (S27); or fall back if the window already left the learned
    distribution (S29)."""
    DIVERGED = "diverged"
    """Prescient: an observation left the learned mean by more than Delta_sigma (S29's
    trigger): fall back, or with ``rescue_search`` first look for another reading."""
    SILENT = "silent"
    """Prescient, ``silent_stream_hand_back``: no observation for longer than the horizon
    covers: fall back (S29's blend)."""
    MOTION_ENDED = "motion ended"
    """Prescient: a rest once the phase reached ``end_phase``, or a pause of
    ``max_pause_ns``: hand back to the delayed signal (S29's blend)."""
    REFIT_DUE = "refit due"
    """Prescient, ``re_recognition``: ``refit_interval_ns`` since the last check and the
    learned motion not over: compare the tasks again and re-estimate alpha."""
    HANDED_BACK = "handed back"
    """Delayed (a predicted motion's end): the blend to the delayed signal is over."""
    FALLBACK_ENDED = "fallback ended"
    """Fallback: the motion rests and the blend to the delayed signal is over."""


@dataclass(frozen=True)
class Transition:
    """One row of the state machine."""

    source: Mode
    event: Event
    targets: tuple[Mode, ...]
    equations: str
    option: str | None = None
    """The :class:`PredictorConfig` flag without which this transition never happens."""


TRANSITIONS: tuple[Transition, ...] = (
    Transition(Mode.IDLE, Event.ONSET, (Mode.RECOGNISING,), "S17"),
    Transition(Mode.RECOGNISING, Event.EARLIER_ONSET, (Mode.RECOGNISING,), "S17, S23"),
    Transition(Mode.RECOGNISING, Event.TWITCH_ENDED, (Mode.IDLE,), "S17"),
    Transition(Mode.RECOGNISING, Event.WINDOW_FULL, (Mode.PRESCIENT, Mode.FALLBACK),
               "S17, S18, S19-S23, S27, S29"),
    Transition(Mode.PRESCIENT, Event.DIVERGED, (Mode.PRESCIENT, Mode.FALLBACK), "S29",
               "rescue_search"),
    Transition(Mode.PRESCIENT, Event.SILENT, (Mode.FALLBACK,), "S29",
               "silent_stream_hand_back"),
    Transition(Mode.PRESCIENT, Event.MOTION_ENDED, (Mode.DELAYED,), "S29"),
    Transition(Mode.PRESCIENT, Event.REFIT_DUE, (Mode.PRESCIENT,), "S17, S18, S19-S22",
               "re_recognition"),
    Transition(Mode.DELAYED, Event.HANDED_BACK, (Mode.IDLE,), "S29"),
    Transition(Mode.FALLBACK, Event.FALLBACK_ENDED, (Mode.IDLE,), "S29"),
)
TRANSITION_BY_EVENT = {(t.source, t.event): t for t in TRANSITIONS}


@dataclass(slots=True)
class Situation:
    """What the observations of the motion in progress say at a tick (S17-S29's
    conditions; times are send stamps, ns)."""

    mode: Mode
    resting: bool
    """The end-effectors have been below the onset speed for ``rest_duration_ns``."""
    pause_ns: int
    """Since the last observation faster than the onset speed."""
    moved: bool
    """An end-effector is at least ``min_motion_m`` from where the motion started (only
    looked at while recognising; True otherwise)."""
    window_ns: int
    """The send-time span of the observations since the onset."""
    n_observations: int
    diverged: bool
    """S29's trigger fired on an observation since the last (re)conditioning."""
    silence_ns: int
    """Since the last observation arrived (robot clock)."""
    silence_limit_ns: int
    phase: float
    """The phase of the latest observation, alpha t* / T_k clamped (S23; 0 unless
    prescient)."""
    since_refit_ns: int
    blending: bool
    """A blend (S27-S29) is in progress."""


def next_event(situation: Situation, config: PredictorConfig) -> Event | None:
    """The event that fires at this tick (None: the mode stays, nothing to re-check).

    The order is the priority: in ``prescient`` a divergence (S29) wins over a silent
    stream, which wins over the motion's end and a refit.
    """
    s = situation
    if s.mode is RECOGNISING:
        if s.resting and (s.pause_ns >= config.max_pause_ns or not s.moved):
            return Event.TWITCH_ENDED
        if (s.window_ns >= config.recognition_window_ns
                and s.n_observations >= config.min_recognition_observations):
            return Event.WINDOW_FULL
        return None
    if s.mode is PRESCIENT:
        if s.diverged:
            return Event.DIVERGED
        if config.silent_stream_hand_back and s.silence_ns > s.silence_limit_ns:
            return Event.SILENT
        if s.resting and (s.phase >= config.end_phase or s.pause_ns >= config.max_pause_ns):
            return Event.MOTION_ENDED
        if (config.re_recognition and s.phase < 1.0
                and s.since_refit_ns >= config.refit_interval_ns):
            return Event.REFIT_DUE
        return None
    if s.mode is DELAYED and not s.blending:
        return Event.HANDED_BACK
    if s.mode is FALLBACK and s.resting and not s.blending:
        return Event.FALLBACK_ENDED
    return None
