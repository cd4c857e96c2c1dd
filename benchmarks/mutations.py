"""Mutation check of the paper's equations: does a test fail when a constant or term changes?

Each mutation is a text substitution in the library (S1's weights, S17, S18, S23-S26,
S27-S29). For each one the source tree is copied to a temporary folder, the substitution
applied there (the working tree is never touched), the targeted tests run against the copy,
and the first failing test is reported. A mutation no test catches is a hole in the suite.

    python benchmarks/mutations.py              # all mutations, a table on stdout
    python benchmarks/mutations.py --only S29   # the mutations whose name contains S29
    python benchmarks/mutations.py --list

Not part of CI (it runs the targeted tests once per mutation: a few minutes on 2 cores).
Exit status: 0 if every mutation is caught, 1 otherwise, 2 on bad usage (a substitution
whose text is not found exactly once: the source moved on, update the table below).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PAPER_TESTS = (
    "tests/promp/test_paper_equations.py",
    "tests/promp/test_blend.py",
    "tests/promp/test_transitions.py",
    "tests/control/test_paper_weights.py",
)
"""The tests run against every mutation."""


@dataclass(frozen=True)
class Mutation:
    name: str
    """Equation and what changes."""
    path: str
    substitutions: tuple[tuple[str, str], ...]
    """(old, new) pairs; each old text must occur exactly once in ``path``."""


MUTATIONS = (
    Mutation("S1 weights 1/0.65/0.72 -> 0.3/0.3/0.5", "teleoplog/control/config.py", (
        ("    hand_weight: float = 1.0\n", "    hand_weight: float = 0.3\n"),
        ("    waist_height_weight: float = 0.65\n", "    waist_height_weight: float = 0.3\n"),
        ("    torso_weight: float = 0.72\n", "    torso_weight: float = 0.5\n"))),
    Mutation("S1 elbow/wrist weight 0.11 -> 0.2", "teleoplog/control/config.py", (
        ("    elbow_wrist_weight: float = 0.11\n", "    elbow_wrist_weight: float = 0.2\n"),)),
    Mutation("S1 paper preset: ZMP bounds -> CoM", "teleoplog/predict/presets.py", (
        ('"support_method": "zmp",', '"support_method": "com",'),)),
    Mutation("S17 |y - mu| -> (y - mu)^2", "teleoplog/promp/recognition.py", (
        ("self.sums += np.abs(y - predicted) @ self.bank.channel_weights",
         "self.sums += (y - predicted) ** 2 @ self.bank.channel_weights"),)),
    Mutation("S17 channel scale dropped from the default", "teleoplog/promp/recognition.py", (
        ("self.inv_scales = 1.0 / model.channel_scales if scaled",
         "self.inv_scales = 1.0 + 0 * model.channel_scales if scaled"),)),
    Mutation("S17 tasks not at their mean duration", "teleoplog/promp/recognition.py", (
        ("rate = (alphas if alphas is not None else 1.0) / self.durations_s",
         "rate = (alphas if alphas is not None else 1.0) / (0.9 * self.durations_s)"),)),
    Mutation("S17 argmin -> argmax", "teleoplog/promp/recognition.py", (
        ("    return int(np.argmin(distances))", "    return int(np.argmax(distances))"),)),
    Mutation("S17 window 0.5 s -> 0.4 s", "teleoplog/predict/interface.py", (
        ("recognition_window_ns: int = NS_PER_S // 2",
         "recognition_window_ns: int = 2 * NS_PER_S // 5"),)),
    Mutation("S17 paper window 1 s -> 0.5 s", "teleoplog/predict/interface.py", (
        ('"recognition_window_ns": NS_PER_S,', '"recognition_window_ns": NS_PER_S // 2,'),)),
    Mutation("S17 paper distances scaled", "teleoplog/predict/interface.py", (
        ('"distance_scale": "none",', '"distance_scale": "channel-std",'),)),
    Mutation("S18 argmin -> argmax over S_alpha", "teleoplog/promp/time_modulation.py", (
        ("return float(np.asarray(candidates)[int(np.argmin(errors))])",
         "return float(np.asarray(candidates)[int(np.argmax(errors))])"),)),
    Mutation("S18 phase alpha t / T -> t / T", "teleoplog/promp/anticipation.py", (
        ("np.multiply.outer(alpha, np.asarray(times, dtype=np.float64))",
         "np.multiply.outer(np.ones_like(alpha), np.asarray(times, dtype=np.float64))"),)),
    Mutation("S18 paper alpha by likelihood", "teleoplog/predict/interface.py", (
        ('"alpha_mode": "discrete",', '"alpha_mode": "likelihood",'),)),
    Mutation("S23 t* = s - t0 shifted by a tick", "teleoplog/promp/prescient.py", (
        ("since_onset = stamp - motion.onset_ns",
         "since_onset = stamp - motion.onset_ns + TICK_NS"),)),
    Mutation("S26 tau_b dropped", "teleoplog/promp/anticipation.py", (
        ("return now_ns - onset_ns + tau_b_ns", "return now_ns - onset_ns"),)),
    Mutation("S26 tau_f dropped (read at t* + tau_b)", "teleoplog/promp/prescient.py", (
        ("start = anticipation_time(now_ns, motion.onset_ns, tau_b_ns)",
         "start = anticipation_time(self.filter.latest.send_ns, motion.onset_ns, tau_b_ns)"),)),
    Mutation("S27 blend weights swapped", "teleoplog/predict/blend.py", (
        ("        mixed = self.source_weight * source\n        mixed += self.beta * target",
         "        mixed = self.beta * source\n        mixed += self.source_weight * target"),)),
    Mutation("S28 sigmoid slope 12 -> 10", "teleoplog/predict/blend.py", (
        ("BETA_STEEPNESS = 12.0", "BETA_STEEPNESS = 10.0"),)),
    Mutation("S28 sigmoid centre 1/2 -> 0.4", "teleoplog/predict/blend.py", (
        ("(progress - 0.5)", "(progress - 0.4)"),)),
    Mutation("S28 Delta y in mm -> cm", "teleoplog/predict/blend.py", (
        ("MM = 1e-3", "MM = 1e-2"),)),
    Mutation("S29 margin 5 cm -> 25 cm", "teleoplog/predict/interface.py", (
        ("fallback_margin: float = 0.05", "fallback_margin: float = 0.25"),)),
    Mutation("S29 learned spread dropped", "teleoplog/promp/prescient.py", (
        ("return mean, spread + self.config.fallback_margin",
         "return mean, 0.0 * spread + self.config.fallback_margin"),)),
    Mutation("S29 std -> variance by default", "teleoplog/predict/interface.py", (
        ('fallback_bound: str = "std"', 'fallback_bound: str = "variance"'),)),
    Mutation("S29 paper: variance -> std", "teleoplog/predict/interface.py", (
        ('"fallback_bound": "variance",', '"fallback_bound": "std",'),)),
)

COPIED = ("teleoplog", "cli", "tests", "pyproject.toml")
LINKED = ("sample_logs", "schemas")


def check_substitutions(mutation: Mutation) -> str:
    """The mutated text of the mutation's file (SystemExit 2 if a substitution is stale)."""
    text = (ROOT / mutation.path).read_text()
    for old, new in mutation.substitutions:
        count = text.count(old)
        if count != 1:
            raise SystemExit(f"mutations.py: {mutation.name}: {old!r} occurs {count} times "
                             f"in {mutation.path} (expected once)")
        text = text.replace(old, new)
    return text


def copy_tree(target: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache")
    for name in COPIED:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, target / name, ignore=ignore)
        else:
            shutil.copy2(source, target / name)
    for name in LINKED:
        if (ROOT / name).exists():
            (target / name).symlink_to(ROOT / name)


def run_tests(tree: Path, tests: tuple[str, ...]) -> tuple[bool, str]:
    """(passed, the first failing test's id or '') of the tests run against ``tree``."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), str(tree / "cli")])}
    command = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
               "-p", "no:randomly", *tests]
    done = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True)
    failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", done.stdout, flags=re.MULTILINE)
    if done.returncode == 0:
        return True, ""
    return False, failed[0] if failed else f"pytest exit {done.returncode}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", default=None, help="Mutations whose name contains this.")
    parser.add_argument("--list", action="store_true", help="List the mutations and exit.")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if args.only is None or args.only in m.name]
    if args.list:
        for m in chosen:
            print(f"{m.name}  ({m.path})")
        return 0
    if not chosen:
        print(f"mutations.py: no mutation matches {args.only!r}", file=sys.stderr)
        return 2
    mutated = {m.name: check_substitutions(m) for m in chosen}
    with tempfile.TemporaryDirectory(prefix="teleoplog-mutations-") as scratch:
        tree = Path(scratch) / "tree"
        copy_tree(tree)
        passed, failing = run_tests(tree, PAPER_TESTS)
        if not passed:
            print(f"mutations.py: the unmutated tests fail ({failing}): fix them first",
                  file=sys.stderr)
            return 1
        rows, missed = [], 0
        for m in chosen:
            path = tree / m.path
            original = path.read_text()
            path.write_text(mutated[m.name])
            try:
                passed, failing = run_tests(tree, PAPER_TESTS)
            finally:
                path.write_text(original)
            missed += passed
            rows.append((m.name, "NOT CAUGHT" if passed else failing))
            print(f"{m.name}: {rows[-1][1]}", file=sys.stderr)
    width = max(len(r[0]) for r in rows)
    print(f"| {'mutation':<{width}} | caught by |")
    print(f"| {'-' * width} | --- |")
    for name, caught in rows:
        print(f"| {name:<{width}} | {caught} |")
    print(f"\n{len(rows) - missed} of {len(rows)} mutations caught")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
