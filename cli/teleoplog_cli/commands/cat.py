"""`teleoplog cat`: the messages of a log, as JSON lines or readable text."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click

from teleoplog_cli.options import NON_NEGATIVE_COUNT, TIME_OFFSET_S


def _topic_list(values: tuple[str, ...]) -> list[str] | None:
    """``--topics a --topics b,c`` as ["a", "b", "c"] (None when not given)."""
    names = [name.strip() for value in values for name in value.split(",") if name.strip()]
    return names or None


@click.command()
@click.argument("log", type=click.Path(path_type=Path))
@click.option("--topics", "topics", multiple=True, metavar="TOPIC[,TOPIC...]",
              help="Only these topics (repeat or separate by commas); default: all.")
@click.option("--start", type=TIME_OFFSET_S, default=None, metavar="S",
              help="First log time, in seconds from the log's first message (inclusive).")
@click.option("--end", type=TIME_OFFSET_S, default=None, metavar="S",
              help="Last log time, in seconds from the log's first message (inclusive).")
@click.option("--json", "as_json", is_flag=True,
              help="One JSON object a line: topic, log_time (ns), type, fields.")
@click.option("--limit", type=NON_NEGATIVE_COUNT, default=None,
              help="Stop after this many messages.")
def cat(log: Path, topics: tuple[str, ...], start: float | None, end: float | None,
        as_json: bool, limit: int | None) -> None:
    """Print the messages of LOG in log-time order, decoded by the file's own schemas.

    Reads only the chunks that hold the topics and the time range asked for. Byte arrays
    are base64 in JSON and shortened in text; non-finite floats are null in JSON.
    """
    from teleoplog.log.message_text import json_line, text_block
    from teleoplog.log.reader import LogReader
    from teleoplog.timebase import NS_PER_S

    if start is not None and end is not None and end < start:
        raise click.BadParameter(f"--end {end} is before --start {start}")
    reader = LogReader(log)
    names = _topic_list(topics)
    for name in names or ():
        reader.topic_type(name)  # an unknown topic: one line naming the known ones
    first = reader.time_range_ns()
    origin = first[0] + reader.epoch_ns if first else 0  # on the file's own clock
    start_ns = None if start is None else origin + round(start * NS_PER_S)
    end_ns = None if end is None else origin + round(end * NS_PER_S)
    types: dict[str, str] = {}
    out = sys.stdout
    try:
        for count, (topic, log_time, msg) in enumerate(
                reader.messages(names, start_ns=start_ns, end_ns=end_ns, file_clock=True)):
            if limit is not None and count >= limit:
                break
            typename = types.get(topic) or types.setdefault(topic, reader.topic_type(topic))
            if as_json:
                out.write(json_line(topic, log_time, typename, msg) + "\n")
            else:
                out.write(text_block(topic, log_time, origin, typename, msg) + "\n")
        out.flush()
    except BrokenPipeError:  # `teleoplog cat LOG | head`: the reader is gone, not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), out.fileno())
        raise SystemExit(0) from None


COMMANDS = [cat]
