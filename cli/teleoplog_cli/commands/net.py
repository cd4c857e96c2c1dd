"""`teleoplog stream` and `teleoplog record udp`: live UDP on loopback (docs/network.md)."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog.log.topics import OPERATOR_REFERENCE, RECEIVED_PACKETS
from teleoplog.net.defaults import DEFAULT_FLUSH_INTERVAL_S, DEFAULT_HELLO_INTERVAL_S
from teleoplog_cli.options import DURATION_S, INTERVAL_S, SEED, SPEED, STREAM_RATE_HZ, output_file


@click.command()
@click.argument("log", type=click.Path(path_type=Path, exists=True, dir_okay=False))
@click.option("--to", "to", required=True, metavar="HOST:PORT",
              help="Where to send the datagrams, e.g. 127.0.0.1:9870.")
@click.option("--topic", default=OPERATOR_REFERENCE, show_default=True,
              help="The operator stream in LOG.")
@click.option("--delay-model", default=None, metavar="SPEC",
              help="Hold each packet back by a delay drawn from SPEC, e.g. 'paper:tau_fd=0.25'.")
@click.option("--loss", default=None, metavar="SPEC",
              help="Drop packets, e.g. 'bernoulli:p=0.01', 'gilbert-elliott:p=0.01,r=0.3'.")
@click.option("--duplicate", default=None, metavar="P", help="Send a packet twice with "
              "probability P.")
@click.option("--seed", type=SEED, default=0, show_default=True)
@click.option("--rate", type=STREAM_RATE_HZ, default=100.0, show_default=True,
              help="Packets per second.")
@click.option("--speed", type=SPEED, default=1.0, show_default=True,
              help="Play the stream this many times faster than real time.")
@click.option("--hello-interval", type=INTERVAL_S, default=DEFAULT_HELLO_INTERVAL_S,
              show_default=True, help="Seconds between two packets announcing the names.")
@click.option("--allow-remote", is_flag=True,
              help="Allow a --to that is not loopback. This is the switch that can move a "
                   "real robot: a teleoperation stream drives whatever listens there. "
                   "Multicast and broadcast addresses are refused, always.")
def stream(log: Path, to: str, topic: str, delay_model: str | None, loss: str | None,
           duplicate: str | None, seed: int, rate: float, speed: float,
           hello_interval: float, allow_remote: bool) -> None:
    """Send LOG's operator stream as UDP datagrams in real time (optionally delayed, lossy).

    Only to loopback (127.0.0.0/8, ::1) unless --allow-remote."""
    import numpy as np

    from teleoplog.errors import ConfigError
    from teleoplog.files.signals import Terminated
    from teleoplog.net.address import check_destination, is_loopback, parse_address
    from teleoplog.net.channel import ForwardChannel
    from teleoplog.net.streamer import check_stream_options, resample_indices, stream_log
    from teleoplog.replay.stream import read_operator_stream

    address = parse_address(to)
    check_destination(address[0], allow_remote=allow_remote)  # before anything is opened
    check_stream_options(rate, speed, hello_interval)
    if seed < 0:
        raise ConfigError(f"the seed must be a whole number >= 0, got {seed}")
    channel = None
    if delay_model or loss or duplicate:
        channel = ForwardChannel.from_specs(delay_model or "constant:0", loss, duplicate)
    columns = read_operator_stream(log, topic, purpose="a stream")
    resample_indices(columns.stamps_ns, rate)  # a rate the span cannot take fails here, first
    duration = (columns.stamps_ns[-1] - columns.stamps_ns[0]) / 1e9 / speed
    click.echo(f"streaming {len(columns.stamps_ns)} samples of {topic} "
               f"({len(columns.channels)} channels, {duration:.1f} s) to "
               f"{address[0]}:{address[1]}"
               f"{'' if is_loopback(address[0]) else ' (not loopback: --allow-remote)'}",
               err=True)
    try:
        report = stream_log(columns.stamps_ns, columns.values, columns.channels, address,
                            channel=channel, rng=np.random.default_rng(seed), rate_hz=rate,
                            speed=speed, hello_interval_s=hello_interval,
                            allow_remote=allow_remote)
    except Terminated:
        raise  # one line and exit 143, from the group
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        raise SystemExit(130) from None
    click.echo(f"sent {report.sent} packets ({report.ticks} ticks, {report.dropped} dropped, "
               f"{report.duplicated} duplicated, {report.hellos} hello), "
               f"{report.bytes_sent} bytes; worst lateness {report.late_ns / 1e6:.1f} ms")


@click.command()
@click.option("--listen", default="127.0.0.1:9870", show_default=True, metavar="HOST:PORT",
              help="Where to listen (port 0: any free port, printed on start).")
@click.option("--out", required=True, callback=output_file,
              help="The MCAP log to write (never replaced, unless --force).")
@click.option("--duration", type=DURATION_S, default=None, help="Stop after this many seconds "
              "(default: at SIGINT / SIGTERM).")
@click.option("--flush-interval", type=INTERVAL_S, default=DEFAULT_FLUSH_INTERVAL_S,
              show_default=True, help="Seconds between two flushes of the log to disk.")
@click.option("--topic", default=RECEIVED_PACKETS, show_default=True)
@click.option("--force", is_flag=True, help="Replace --out if it exists, or record even "
              "though an unfinished recording's .partial file is there (it is kept): a "
              "recording cannot be made again.")
def udp(listen: str, out: Path, duration: float | None, flush_interval: float,
        topic: str, force: bool) -> None:
    """Record the operator packets arriving over UDP into an MCAP log."""
    from teleoplog.net.address import is_loopback, parse_address
    from teleoplog.net.recorder import UdpRecorder, check_duration

    host, port = parse_address(listen, allow_any_port=True)
    check_duration(duration)
    with UdpRecorder(out, host, port, topic=topic, flush_interval_s=flush_interval,
                     overwrite=force) as recorder:
        where = f"{recorder.address[0]}:{recorder.address[1]}"
        note = "" if is_loopback(host) else " (not loopback: reachable from the network)"
        stats = recorder.run(duration, on_start=lambda: click.echo(
            f"listening on {where}{note}, recording to {out}", err=True))
    click.echo(f"recorded {stats.recorded} packets ({stats.datagrams} datagrams, "
               f"{stats.hellos} hello, {stats.malformed_total} malformed, "
               f"{stats.unnamed_dropped} without names, {stats.foreign} from other senders, "
               f"{stats.renamed} renaming hello) to {out}"
               + (f" from {stats.sender}" if stats.sender else ""))
    if stats.intruded:
        others = ", ".join(stats.foreign_senders)
        click.echo(f"teleoplog: warning: {stats.foreign} datagrams from other senders"
                   + (f" ({others})" if others else "") + f" and {stats.renamed} HELLOs "
                   f"renaming the channels were ignored: only {stats.sender}'s stream is "
                   "recorded", err=True)


COMMANDS = [stream]
RECORD_SUBCOMMANDS = [udp]
