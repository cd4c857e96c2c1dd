"""A robot-side recording (``teleoplog record udp``) as an operator log.

What the robot received is the operator's stream minus what the network lost: one sample
per sequence number that arrived (a duplicate counted once), at its send stamp (the
operator's clock), in sequence order. Lost packets are gaps in the stream (nothing is
invented for them), which the log's metadata counts. The result trains and replays like
any operator log under a delay model. It is not the stream the recorded network carried:
that one is the log that was streamed, which ``replay --delays-from`` the recording replays
packet by packet (the imported log, numbered without the lost packets, is refused there
once the recording lost any).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from teleoplog.data.demo_logs import find_logs, write_reference_demonstration
from teleoplog.data.importers.layout import check_split, log_path, number_within_groups, task_label
from teleoplog.errors import ImportFormatError
from teleoplog.log import LogReader
from teleoplog.net.logs import read_packets
from teleoplog.provenance import provenance
from teleoplog.timebase import NS_PER_S, TICK_NS

NOMINAL_RATE_HZ = 1e9 / TICK_NS
"""The operator stream's rate (one sample per 100 Hz tick, Appendix III)."""


class ReceivedRateWarning(UserWarning):
    """A recording's packets were not sent at the operator stream's nominal rate."""


class ForeignPacketsWarning(UserWarning):
    """A recording's recorder met datagrams of other senders (or renaming HELLOs)."""


def warn_foreign_packets(path: Path) -> None:
    """Warn when the recorder of ``path`` ignored datagrams that were not its stream's
    (``foreign``, ``renamed`` in its ``recorder`` metadata): someone else was sending."""
    reader = LogReader(path)
    foreign = int(reader.metadata_value("recorder", "foreign", 0) or 0)
    renamed = int(reader.metadata_value("recorder", "renamed", 0) or 0)
    if foreign or renamed:
        sender = reader.metadata_value("recorder", "sender", "?")
        warnings.warn(f"{path}: while it was recorded, {foreign} datagrams came from other "
                      f"senders than {sender} and {renamed} HELLOs tried to rename the "
                      "channels (ignored, not imported): another process was sending to the "
                      "recorder's port", ForeignPacketsWarning, stacklevel=3)


def received_stream(path: Path, topic: str | None = None
                    ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], dict[str, float]]:
    """(send stamps [n], values [n, C], channel names, counts) of a recording's packets:
    one row per sequence number received, in sequence order."""
    table = read_packets(path, topic)
    warn_foreign_packets(path)
    if not table.names or len(table.names) != table.values.shape[1]:
        raise ImportFormatError(f"{path}: the packets do not name their {table.values.shape[1]} "
                                "values")
    seq, first, which = np.unique(table.seq, return_index=True, return_inverse=True)
    if len(seq) < 2:  # counted without the duplicates
        raise ImportFormatError(f"{path}: {len(seq)} distinct packets received; an operator "
                                "log needs at least 2")
    stamps, values = table.send_ns[first], table.values[first]  # the first arrival of each
    copies = values[which]
    same = (table.values == copies) | (np.isnan(table.values) & np.isnan(copies))
    again = np.flatnonzero((table.send_ns != stamps[which]) | ~same.all(axis=1))
    if again.size:  # a repeated seq that is not a copy: the streamer was restarted
        k = int(again[0])
        raise ImportFormatError(f"{path} holds more than one stream: packet {table.seq[k]} "
                                "arrived with two different send stamps or values (was the "
                                "streamer restarted?); record each stream on its own")
    if np.any(np.diff(stamps) <= 0):
        k = int(np.flatnonzero(np.diff(stamps) <= 0)[0])
        raise ImportFormatError(f"{path}: packet {seq[k + 1]} was sent no later than packet "
                                f"{seq[k]}: not one operator stream")
    rate_hz = (seq[-1] - seq[0]) / ((stamps[-1] - stamps[0]) / NS_PER_S)  # one per seq
    if abs(rate_hz - NOMINAL_RATE_HZ) > 0.2 * NOMINAL_RATE_HZ:
        warnings.warn(f"{path}: its packets were sent at {rate_hz:.0f} Hz, not the "
                      f"{NOMINAL_RATE_HZ:.0f} Hz of a teleoperation stream (streamed faster "
                      "or slower than real time, `stream --speed`?): the imported log's "
                      "motions are that much faster or slower", ReceivedRateWarning,
                      stacklevel=3)
    counts = {"received": int(len(table.seq)), "samples": int(len(seq)),
              "duplicates": int(len(table.seq) - len(seq)),
              "lost": int(seq[-1] - seq[0] + 1 - len(seq)),
              "first_seq": int(seq[0]), "rate_hz": round(float(rate_hz), 2)}
    return stamps, values, tuple(table.names), counts


def import_received(sources: Sequence[Path | str], out_dir: Path | str, *,
                    task: str | None = None, split: str = "train",
                    topic: str | None = None) -> list[Path]:
    """Convert recordings into ``out_dir/<split>/<task>/<n>.mcap`` operator logs.

    ``task`` defaults to each recording's file name (as a task label). Every recording
    is read and checked before the first log is written.
    """
    check_split(split)
    files = find_logs(sources)
    streams = [received_stream(p, topic) for p in files]
    tasks = [task_label(task) if task else task_label(p.stem) for p in files]
    written = []
    for path, (stamps, values, names, counts), label, repetition in zip(
            files, streams, tasks, number_within_groups(tasks), strict=True):
        info = {"dataset": "received", "task": label, "split": split,
                "repetition": str(repetition), "source": path.name,
                **{key: str(value) for key, value in counts.items()}}
        made_by = provenance("import received", {"task": label, "split": split,
                                                 "topic": topic}, inputs=[path])
        written.append(write_reference_demonstration(
            log_path(Path(out_dir), split, label, repetition), stamps, values, names, info,
            made_by))
    return written
