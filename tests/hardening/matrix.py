"""The bad-input matrix: every command x every class of bad input (docs/hardening.md).

Classes (each case's ``cause``):

- ``path:*``: what stands where a command reads a file or folder: missing, empty, text,
  a cut header, 8 bytes of magic, random bytes, a 300-character name, a symlink loop, a
  dangling link, ``file/x.mcap`` (not a folder), a folder without logs, a folder named
  like a log, a deeply nested JSON document;
- ``content:*``: a real log with a bad stream (schema, NaN, infinity, stamps backwards
  or repeated, one sample, no topic, two samples 1e7 s apart, a 1e4 s gap, stamps past
  2038), a broken model, a broken manifest;
- ``number:*``: every numeric option of every command (found by introspecting the click
  commands), with NaN, infinities, 1e308, 1e-300, 2**31, text, and the ends of its
  documented range just outside;
- ``spec:*``: the spec strings (delay, loss, duplication, sweeps, horizons, addresses,
  camera sizes, tolerances) with the same extremes;
- ``out:*``: where a command writes: a 300-character name, inside a file, a folder
  where a file is expected (and the reverse), under /proc, a read-only and a full file
  system (a tmpfs in a mount namespace of the case's own).

Decompression bombs, FIFOs and /dev/zero are another class, tested with the MCAP reader
(not here: a FIFO would block a reader until it is refused as a non-regular file).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path

import click
import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.log import LogWriter
from teleoplog.log.packet_template import PacketTemplate
from teleoplog.log.topics import RECEIVED_PACKETS
from teleoplog.log.types import PACKET
from teleoplog_cli.main import cli
from teleoplog_cli.options import BoundedFloat, BoundedInt
from tests.hardening.forked import Case
from tests.hardening.inputs import SAMPLES, write_reference_log

LONG = "A" * 300
MS = 1_000_000
GOOD_TRAIN = str(SAMPLES / "train" / "pick_low")


def make_odd_paths(folder: Path) -> dict[str, Path]:
    """One path per ``path:*`` class (the things a careless or hostile user passes)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"missing": folder / "missing.mcap", "long_name": folder / f"{LONG}.mcap",
             "not_a_folder": folder / "file.txt" / "x.mcap"}
    (folder / "file.txt").write_text("a file, not a folder\n")
    (folder / "empty.mcap").write_bytes(b"")
    paths["empty_file"] = folder / "empty.mcap"
    (folder / "text.mcap").write_text("time,x\n0,1\n")
    paths["text"] = folder / "text.mcap"
    (folder / "magic_only.mcap").write_bytes(b"\x89MCAP0\r\n")
    paths["magic_only"] = folder / "magic_only.mcap"
    (folder / "junk.mcap").write_bytes(np.random.default_rng(16).bytes(4096))
    paths["random_bytes"] = folder / "junk.mcap"
    loop = folder / "loop.mcap"
    if not os.path.lexists(loop):
        os.symlink(loop.name, loop)
    paths["symlink_loop"] = loop
    dangling = folder / "dangling.mcap"
    if not os.path.lexists(dangling):
        os.symlink("nowhere.mcap", dangling)
    paths["dangling_link"] = dangling
    (folder / "empty_dir").mkdir(exist_ok=True)
    paths["folder_without_logs"] = folder / "empty_dir"
    (folder / "dir.mcap").mkdir(exist_ok=True)
    paths["folder_named_mcap"] = folder / "dir.mcap"
    (folder / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    paths["deep_json"] = folder / "deep.json"
    return paths


def make_time_logs(folder: Path) -> dict[str, Path]:
    """Operator logs whose stamps blow up a tick loop or a 32-bit field."""
    folder.mkdir(parents=True, exist_ok=True)
    n = len(REFERENCE_CHANNELS)
    ramp = np.linspace(0.0, 0.1, 100)[:, None] * np.ones((1, n))
    logs = {"far_apart": write_reference_log(folder / "far.mcap", np.array([0, 10**16]),
                                             np.zeros((2, n)))}
    gap = np.concatenate([np.arange(50) * 10 * MS, 10**13 + np.arange(50) * 10 * MS])
    logs["gap"] = write_reference_log(folder / "gap.mcap", gap, ramp)
    near_2038 = (2**31 - 1) * 10**9 - 10**9 + np.arange(100) * 10 * MS  # absolute
    logs["near_2038"] = write_reference_log(folder / "y2038.mcap", near_2038 - _epoch_ns(), ramp)
    return logs


def _epoch_ns() -> int:
    """What the writer adds to the stamps it is given (the time base of issue 17, where
    there is one; 0 where stamps are written as given)."""
    try:
        from teleoplog.log.time_base import SYNTHETIC_EPOCH_NS
    except ImportError:
        return 0
    return int(SYNTHETIC_EPOCH_NS)


def make_recording(path: Path, n: int = 50) -> Path:
    """A `record udp` recording (the packets of a 100 Hz stream), written directly."""
    template = PacketTemplate(tuple(REFERENCE_CHANNELS))
    with LogWriter(path) as writer:
        for k in range(n):
            send = 1_700_000_000 * 10**9 + k * 10 * MS
            writer.write_serialized(RECEIVED_PACKETS, PACKET, template.serialize(
                k, send, send + 5 * MS, np.full(len(REFERENCE_CHANNELS), 0.01 * k)),
                send + 5 * MS)
    return path


def make_manifests(folder: Path, log: Path) -> dict[str, Path]:
    """Broken golden manifests (content classes of `golden`)."""
    folder.mkdir(parents=True, exist_ok=True)
    good_case = {"name": "a", "input": str(log), "config": {"predictor": "delayed", "ik": False}}
    bodies = {"not_json": "{cases: [}", "list": "[1, 2]", "null": "null",
              "cases_not_list": {"cases": 3},
              "escaping_name": {"cases": [{**good_case, "name": "../../escaped"}]},
              "unknown_option": {"cases": [{**good_case, "config": {"warp": 9}}]},
              "negative_seed": {"cases": [{**good_case, "config": {"predictor": "delayed",
                                                                   "seed": -3}}]},
              "nan_delay": {"cases": [{**good_case, "config": {"predictor": "delayed",
                                                               "backward_delay_s": "nan"}}]},
              "input_missing": {"cases": [{**good_case, "input": "missing.mcap"}]}}
    paths = {}
    for name, body in bodies.items():
        path = folder / f"{name}.json"
        path.write_text(body if isinstance(body, str) else json.dumps(body))
        paths[name] = path
    return paths


# -- the commands --------------------------------------------------------------------------
def command_table(s: dict) -> dict[str, dict]:
    """Per command: how a bad input is put in (``inputs``: argv builders by role), the
    good command line for the option and output classes (``base``), and its output."""
    log, short, model = str(s["log"]["good"]), str(s["log"]["short"]), str(s["model"]["good"])
    human, joints = str(s["human"]["good"]), str(s["joints"]["good"])
    replayed, csv, recording = str(s["replayed"]), str(s["csv"]), str(s["recording"])
    replay_tail = ["--model", model, "--no-ik", "--predictor", "delayed"]
    return {
        "info": {"inputs": {"log": lambda p: ["info", p]}, "base": ["info", log]},
        "diff": {"inputs": {"log": lambda p: ["diff", p, log],
                            "log-b": lambda p: ["diff", log, p]},
                 "base": ["diff", log, log]},
        "replay": {"inputs": {"stream": lambda p: ["replay", p, *replay_tail, "--out", "o.mcap"],
                              "model": lambda p: ["replay", short, "--model", p, "--no-ik",
                                                  "--out", "o.mcap"],
                              "delays": lambda p: ["replay", short, *replay_tail,
                                                   "--delays-from", p, "--out", "o.mcap"]},
                   "base": ["replay", short, *replay_tail], "out": ("file", "--out")},
        "batch replay": {"inputs": {"folder": lambda p: ["batch", "replay", p, "--out", "b",
                                                         "--predictor", "delayed"],
                                    "model": lambda p: ["batch", "replay", short, "--model", p,
                                                        "--out", "b"]},
                         "base": ["batch", "replay", short, "--predictor", "delayed",
                                  "--no-ik"], "out": ("folder", "--out")},
        "batch retarget": {"inputs": {"folder": lambda p: ["batch", "retarget", p, "--out",
                                                           "b"]},
                           "base": ["batch", "retarget", human], "out": ("folder", "--out")},
        "batch track": {"inputs": {"folder": lambda p: ["batch", "track", p, "--out", "b"]},
                        "base": ["batch", "track", short, "--settle-ticks", "0"],
                        "out": ("folder", "--out")},
        "demo": {"inputs": {}, "base": ["demo"], "out": ("folder-parse", "--out")},
        "eval": {"inputs": {"logs": lambda p: ["eval", p, "--model", model, "--no-ik",
                                               "--no-lstm"],
                            "model": lambda p: ["eval", log, "--model", p, "--no-ik",
                                                "--no-lstm"]},
                 "base": ["eval", log, "--model", model, "--no-ik", "--no-lstm"],
                 "out": ("folder-parse", "--out")},
        "results": {"inputs": {}, "base": ["results", "--out", "r.md", "--quick"],
                    "out": ("folder-parse", "--work")},
        "golden check": {"inputs": {"manifest": lambda p: ["golden", "check", p]},
                         "base": ["golden", "check", str(s["manifest"]["not_json"])]},
        "golden update": {"inputs": {"manifest": lambda p: ["golden", "update", p]},
                          "base": ["golden", "update", str(s["manifest"]["not_json"])]},
        "train": {"inputs": {"logs": lambda p: ["train", p, "--out", "m.npz"]},
                  "base": ["train", GOOD_TRAIN, "--onset-speed", "0.02"],
                  "out": ("file", "--out")},
        "stream": {"inputs": {"stream": lambda p: ["stream", p, "--to", "127.0.0.1:9"]},
                   "base": ["stream", log, "--to", "127.0.0.1:9", "--speed", "1000"]},
        "record udp": {"inputs": {}, "base": ["record", "udp", "--listen", "127.0.0.1:0",
                                              "--duration", "0.2"],
                       "out": ("file-no-full", "--out")},
        "record synth": {"inputs": {}, "base": ["record", "synth"], "out": ("folder", "--out")},
        "import andydata": {"inputs": {"folder": lambda p: ["import", "andydata", p, "--out",
                                                            "i"]},
                            "base": ["import", "andydata", str(s["odd"]["folder_without_logs"])]},
        "import xsens": {"inputs": {"csv": lambda p: ["import", "xsens", p, "--out", "i"]},
                         "base": ["import", "xsens", csv, "--task", "raise"],
                         "out": ("folder", "--out")},
        "import rosbag": {"inputs": {"bag": lambda p: ["import", "rosbag", p, "--out", "i"]},
                          "base": ["import", "rosbag", human], "out": ("folder", "--out")},
        "import received": {"inputs": {"recording": lambda p: ["import", "received", p,
                                                               "--out", "i"]},
                            "base": ["import", "received", recording],
                            "out": ("folder", "--out")},
        "retarget": {"inputs": {"human": lambda p: ["retarget", p, "--out", "r.mcap"]},
                     "base": ["retarget", human], "out": ("file", "--out")},
        "track": {"inputs": {"reference": lambda p: ["track", p, "--out", "t.mcap",
                                                     "--settle-ticks", "0"]},
                  "base": ["track", short, "--settle-ticks", "0"], "out": ("file", "--out")},
        "simulate": {"inputs": {"joints": lambda p: ["simulate", p, "--out", "s.mcap",
                                                     "--no-cameras"]},
                     "base": ["simulate", joints, "--no-cameras"], "out": ("file", "--out")},
        "view": {"inputs": {"replay": lambda p: ["view", p, "--rrd", "v.rrd"]},
                 "base": ["view", replayed], "out": ("file", "--rrd")},
    }


PATH_CLASSES = ("missing", "empty_file", "text", "magic_only", "random_bytes", "long_name",
                "symlink_loop", "dangling_link", "not_a_folder", "folder_without_logs",
                "folder_named_mcap", "deep_json")
STREAM_CONTENT = ("wrong_schema", "nan", "inf", "backwards", "repeated", "one_sample", "empty",
                  "missing_topic", "far_apart", "gap", "near_2038")
"""Bad operator streams (``log`` fixtures and :func:`make_time_logs`)."""
CONTENT_BY_ROLE: dict[str, tuple[tuple[str, str], ...]] = {
    "stream": tuple(("log", k) for k in STREAM_CONTENT) + (("log", "other_channels"),),
    "reference": tuple(("log", k) for k in ("wrong_schema", "nan", "backwards", "empty",
                                            "missing_topic", "other_channels", "near_2038")),
    "logs": tuple(("log", k) for k in ("wrong_schema", "nan", "inf", "backwards", "repeated",
                                       "one_sample", "empty", "missing_topic", "no_task")),
    "model": tuple(("model", k) for k in ("newer", "object_array", "object_header",
                                          "not_a_model")) + (("log", "good"),),
    "human": tuple(("human", k) for k in ("nan", "backwards", "wrong_schema"))
    + (("log", "good"),),
    "joints": tuple(("joints", k) for k in ("nan", "backwards", "wrong_schema"))
    + (("log", "good"),),
    "replay": (("log", "good"), ("log", "empty"), ("human", "good")),
    "manifest": tuple(("manifest", k) for k in ("not_json", "list", "null", "cases_not_list",
                                                "escaping_name", "unknown_option",
                                                "negative_seed", "nan_delay",
                                                "input_missing")),
    "recording": (("log", "good"), ("log", "empty")),
    "delays": (("log", "good"), ("log", "empty"), ("odd", "text")),
}
"""Which real-but-wrong inputs each kind of input gets (a role's own bad contents)."""
VALID_INPUTS: dict[tuple[str, str], str] = {
    ("stream", "content:log:near_2038"): "a stream stamps its packets with the wall clock",
    ("stream", "content:log:other_channels"): "a stream sends whatever channels a log holds",
    ("track", "content:log:near_2038"): "tracking adds no time: its stamps still fit",
}
"""(command, cause) pairs that are not bad input for that command, and why."""
PER_JOB_FAILURES = {"path:empty_file", "path:text", "path:magic_only", "path:random_bytes",
                    "path:deep_json", "out:full_fs"}
"""A batch runs every log it is given: a log it cannot read (or write) fails as a job,
with one ``failed:`` line and exit 1, while the others go on (docs/batch.md)."""
PATH_ROLES_ONLY = {"folder", "csv", "bag", "log", "log-b"}
"""Roles that only get the path classes (their contents are anything: info reads any log)."""


def number_values(kind: click.ParamType) -> list[str]:
    """Values just outside, or far outside, a bounded option's documented range."""
    if not isinstance(kind, BoundedInt | BoundedFloat):  # a plain type: no documented range
        return ["nan", "inf", "1e308", "-1e308", "2147483648", "abc", ""]
    if isinstance(kind, BoundedInt):
        values = ["1.5", "abc", "", "1e3", "nan", str(kind.max + 1), str(kind.min - 1),
                  *(v for v in ("2147483648", "-2147483649", "18446744073709551616", "-1")
                    if not kind.min <= int(v) <= kind.max)]
    else:
        values = ["nan", "inf", "-inf", "1e308", "-1e308", "1e999", "abc", "", "0x10",
                  f"{kind.high * 10:g}", f"{kind.low - 1:g}"]
        if kind.low_open:
            values.append(f"{kind.low:g}")
        if kind.low_open or kind.low > 1e-300:
            values.append("1e-300")
        if kind.low > 0:
            values.append(f"{kind.low / 2:g}")
    return list(dict.fromkeys(values))


SPEC_VALUES: dict[str, list[str]] = {
    "delay": ["constant:1e9", "constant:inf", "constant:nan", "constant:-1", "constant:1e308",
              "normal:mean=1e308,std=1", "normal:mean=0.1,std=inf", "paper:tau_fd=1e300",
              "uniform:low=2,high=1", "pareto:mean=nan", "teleport:1", "constant:",
              "constant:abc", ":", "normal:mean=0.1,std=0.01,extra=1"],
    "loss": ["bernoulli:p=nan", "bernoulli:p=2", "bernoulli:p=-1", "bernoulli:p=inf",
             "gilbert-elliott:p=0.1,r=inf", "gilbert-elliott:p=2,r=0.1", "bernoulli:",
             "nope:1", "bernoulli:p=abc"],
    "probability": ["nan", "2", "-1", "inf", "abc", "1e308", "150%"],
    "horizons": ["inf", "nan", "1e308", "-1", "0", "abc", ",", "1e999"],
    "sweep": ["0:inf:0.1", "0:1e308:1e-300", "nan:1:0.1", "1:0:0.1", "0:1:0", "0:1:-1",
              "abc", "0:1", "0:1e9:1", "inf", "-1,2"],
    "tolerance": ["abc", "-1", "nan", "/x=abc", "a=1,2,3", "/x=-1"],
    "camera": ["0x0", "100000x100000", "-1x5", "big", "1e308x2", "", "10x"],
    "to": ["example.org:9", "127.0.0.1:0", "127.0.0.1:70000", "127.0.0.1:x", "127.0.0.1",
           "", "[::1]:99999", "127.0.0.1:-1"],
    "listen": ["127.0.0.1:x", "127.0.0.1:70000", "192.0.2.1:0", "abc", "127.0.0.1:-5"],
}
SPEC_OPTIONS: dict[str, dict[str, str]] = {
    "replay": {"--forward-delay": "delay", "--loss": "loss", "--duplicate": "probability",
               "--backward-delay-model": "delay"},
    "batch replay": {"--forward-delay": "delay", "--loss": "loss"},
    "stream": {"--delay-model": "delay", "--loss": "loss", "--duplicate": "probability",
               "--to": "to"},
    "eval": {"--horizons": "horizons", "--sweep": "sweep", "--forward-delay": "delay"},
    "diff": {"--tolerance": "tolerance"},
    "simulate": {"--camera-size": "camera"},
    "record udp": {"--listen": "listen"},
}


def leaf_commands() -> Iterator[tuple[str, click.Command]]:
    """Every runnable command of the CLI, by its full name (``batch replay``)."""
    def walk(prefix: str, group: click.Group) -> Iterator[tuple[str, click.Command]]:
        context = click.Context(group)  # list_commands/get_command: a lazy group loads here
        for name in sorted(group.list_commands(context)):
            command = group.get_command(context, name)
            full = f"{prefix} {name}".strip()
            if isinstance(command, click.Group):
                yield from walk(full, command)
            else:
                yield full, command

    yield from walk("", cli)


def numeric_options(command: click.Command) -> list[tuple[str, click.ParamType]]:
    """(--name, type) of a command's options that take a number."""
    found = []
    for param in command.params:
        if isinstance(param, click.Option) and not param.is_flag and isinstance(
                param.type, BoundedFloat | BoundedInt | click.types.FloatParamType
                | click.types.IntParamType):
            found.append((max(param.opts, key=len), param.type))
    return found


def generic_entry(name: str, command: click.Command, s: dict) -> dict:
    """A command the table does not know yet: the path classes at its first argument
    (a log, as most commands read), its options with a good log there."""
    words = name.split()
    if not any(isinstance(p, click.Argument) and p.required for p in command.params):
        return {"inputs": {}, "base": words}
    log = str(s["log"]["good"])
    return {"inputs": {"log": lambda p: [*words, p]}, "base": [*words, log]}


def build_matrix(s: dict, workdir: Path) -> list[Case]:
    """Every case of the matrix; ``s`` holds the fixtures (see the test)."""
    commands = dict(leaf_commands())
    table = command_table(s)
    for name, command in commands.items():
        if name not in table:
            table[name] = generic_entry(name, command, s)
    cases: list[Case] = []

    def add(name: str, argv: list[str], command: str, cause: str, fs: str | None = None
            ) -> None:
        if (command, cause) in VALID_INPUTS:
            return
        per_job = command.startswith("batch ") and cause in PER_JOB_FAILURES and name != "model"
        expect = 1 if per_job else 2
        index = len(cases)
        cases.append(Case(f"{command.replace(' ', '-')}/{cause}/{name}", argv, command, cause,
                          fs, workdir / f"c{index}", expect))

    for command, entry in table.items():
        for role, build in entry["inputs"].items():
            for kind in PATH_CLASSES:
                add(role, build(str(s["odd"][kind])), command, f"path:{kind}")
            if role in PATH_ROLES_ONLY:
                continue
            for source, kind in CONTENT_BY_ROLE.get(role, ()):
                add(role, build(str(s[source][kind])), command, f"content:{source}:{kind}")
        base = entry["base"]
        out_kind, out_option = entry.get("out", (None, None))
        tail = [] if out_option is None else [out_option, _good_out(out_kind, out_option)]
        for option, kind in numeric_options(commands[command]):
            for value in number_values(kind):
                add(f"{option}={value}", [*base, *tail, option, value], command,
                    f"number:{option}")
        for option, family in SPEC_OPTIONS.get(command, {}).items():
            for value in SPEC_VALUES[family]:
                add(f"{option}={value}", [*base, *tail, option, value], command,
                    f"spec:{family}")
        if out_option is not None:
            for cause, value, fs in _out_values(out_kind, out_option, s):
                add(cause, [*base, out_option, value], command, f"out:{cause}", fs)
    return cases


def _good_out(kind: str, option: str) -> str:
    return "out.rrd" if option == "--rrd" else "out.mcap" if kind.startswith("file") else "o"


def _out_values(kind: str, option: str, s: dict) -> list[tuple[str, str, str | None]]:
    """(cause, value, fs) of the output classes of an output of ``kind``."""
    odd = s["odd"]
    suffix = ".rrd" if option == "--rrd" else ".mcap"
    file_name = "out" + suffix
    values = [("long_name", f"{LONG}{suffix}", None),
              ("inside_a_file", str(odd["not_a_folder"].parent / f"x{suffix}"), None)]
    if kind.startswith("file"):
        values += [("ends_with_separator", "out/", None),
                   ("is_a_folder", str(odd["folder_without_logs"]), None),
                   ("under_proc", f"/proc/teleoplog{suffix}", None),
                   ("readonly_fs", file_name, "readonly")]
        if kind != "file-no-full":
            values.append(("full_fs", file_name, "full"))
    else:
        values.append(("is_a_file", str(odd["not_a_folder"].parent), None))
        if kind == "folder":
            values += [("under_proc", "/proc/teleoplog_out", None),
                       ("readonly_fs", "o", "readonly"), ("full_fs", "o", "full")]
    return values
