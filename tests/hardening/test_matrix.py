"""The bad-input matrix (issue 16): every command x every class, one forked child a case.

Each case must be refused as a user expects it: exit code 2, one ``teleoplog: error:``
line on stderr (warning lines aside), no traceback, no hang, within its timeout. The
figures (cases, causes, failures, time) are printed and written to the JSON file named
by ``TELEOPLOG_MATRIX_REPORT`` when set (docs/hardening.md quotes them).
"""

from __future__ import annotations

import json
import os
import resource
import time
import warnings
from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from teleoplog_cli.main import cli
from tests.hardening import matrix
from tests.hardening.forked import judge, run_cases
from tests.hardening.inputs import write_segment_csv

MIN_CASES = 1000


@pytest.fixture(scope="module")
def sources(tmp_path_factory, bad_logs, models, human_logs, joint_logs) -> dict:
    root = tmp_path_factory.mktemp("matrix_sources")
    odd = matrix.make_odd_paths(root / "odd")
    logs = {**bad_logs, **matrix.make_time_logs(root / "time")}
    replayed = root / "replayed.mcap"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        done = CliRunner().invoke(cli, ["replay", str(bad_logs["short"]), "--predictor",
                                        "delayed", "--no-ik", "--out", str(replayed)])
    assert done.exit_code == 0, done.output
    return {"log": logs, "model": models, "human": human_logs, "joints": joint_logs,
            "odd": odd, "replayed": replayed,
            "csv": write_segment_csv(root / "csv" / "p1.csv"),
            "recording": matrix.make_recording(root / "received.mcap"),
            "manifest": matrix.make_manifests(root / "golden", bad_logs["good"])}


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def test_every_numeric_option_is_a_shared_bounded_type():
    """A plain float or int option would take 1e308 or NaN: each has a documented range."""
    plain = [f"{name} {option}" for name, command in matrix.leaf_commands()
             for option, kind in matrix.numeric_options(command)
             if not isinstance(kind, matrix.BoundedFloat | matrix.BoundedInt)]
    assert not plain, plain


def test_bad_input_matrix(sources, tmp_path):
    cases = matrix.build_matrix(sources, tmp_path / "cases")
    assert len(cases) >= MIN_CASES, len(cases)
    assert {c.command for c in cases} == {name for name, _ in matrix.leaf_commands()}
    began, cpu_before = time.monotonic(), _children_cpu()
    outcomes = run_cases(cases, tmp_path / "logs", jobs=min(2, os.cpu_count() or 1))
    seconds = time.monotonic() - began
    verdicts = [(o, judge(o)) for o in outcomes if not o.skipped]
    failures = [(o.case.name, verdict, o.stderr.strip()[-300:]) for o, verdict in verdicts
                if verdict]
    figures = {
        "cases": len(cases), "run": len(verdicts), "skipped": len(outcomes) - len(verdicts),
        "commands": len({c.command for c in cases}),
        "causes": len({c.cause for c in cases}),
        "classes": dict(sorted(Counter(c.cause.split(":")[0] for c in cases).items())),
        "tracebacks": sum("Traceback" in o.stderr for o in outcomes),
        "hangs": sum(o.hung for o in outcomes), "failures": len(failures),
        "seconds": round(seconds, 1),
        "seconds_by_class": {k: round(sum(o.seconds for o in outcomes
                                          if o.case.cause.startswith(k)), 1)
                             for k in ("path", "content", "number", "spec", "out")},
        "cpu_seconds_of_children": round(_children_cpu() - cpu_before, 1),
        "slowest": sorted(((round(o.seconds, 2), o.case.name) for o in outcomes),
                          reverse=True)[:5],
    }
    print(json.dumps(figures, indent=1))
    if os.environ.get("TELEOPLOG_MATRIX_REPORT"):
        Path(os.environ["TELEOPLOG_MATRIX_REPORT"]).write_text(json.dumps(
            {**figures, "failed": failures}, indent=1))
    assert not failures, "\n".join(f"{n}: {v} | {e}" for n, v, e in failures[:40])
