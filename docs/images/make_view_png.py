"""Render docs/images/view.png: a screenshot of the Rerun viewer showing `teleoplog view`'s output.

Run from the repository root:

    python docs/images/make_view_png.py            # trains, replays, views, screenshots
    python docs/images/make_view_png.py --replay OUT.mcap --time 6.5

Without ``--replay`` it trains a ProMP model on sample_logs/multiple-tasks/train, replays
the test motion pick_low/0 at the paper's 1.5 s round trip with the whole-body IK on the
simulated robot side (MuJoCo, with its head and third-person cameras; ``--robot-side
kinematic`` for the IK alone), and writes its recording with
:func:`teleoplog.viz.write_rrd`. The real Rerun viewer (the one
rerun-sdk ships) then runs headless (``ViewerClient.spawn(headless=True)``), opens the
recording with its default blueprint, moves the time cursor and saves a screenshot.
Headless rendering needs a Vulkan adapter: a GPU, or Mesa's software one (lavapipe,
Debian package ``mesa-vulkan-drivers``).
"""

from __future__ import annotations

import argparse
import socket
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "cli")]

from teleoplog.viz.recording import viewer_executable, write_rrd  # noqa: E402

SAMPLES = ROOT / "sample_logs" / "multiple-tasks"


def make_replay(folder: Path, robot_side: str) -> Path:
    """A compensated replay of one test motion (ProMP predictor, IK)."""
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp.training import train_model
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    model = folder / "model.npz"
    train_model(load_demonstrations(sorted((SAMPLES / "train").glob("*/*.mcap")))).save(model)
    out = folder / "pick_low_0.mcap"
    replay_log(SAMPLES / "test" / "pick_low" / "0.mcap", out, model,
               ReplayConfig(robot_side=robot_side))
    return out


def prescient_middle_s(replay: Path) -> float:
    """Seconds since the first tick at the middle of the first prescient stretch."""
    from teleoplog.viz import read_replay

    trace = read_replay(replay).predictor
    ticks = [i for i, mode in enumerate(trace.modes) if mode == "prescient"]
    at = ticks[len(ticks) // 2] if ticks else len(trace.modes) // 2
    return float(trace.stamps_ns[at] - trace.stamps_ns[0]) / 1e9


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def screenshot(rrd: Path, png: Path, at_s: float) -> None:
    from rerun.experimental import ViewerClient

    viewer = ViewerClient.spawn(headless=True, port=free_port(), hide_welcome_screen=True,
                                executable_path=viewer_executable())
    try:
        viewer.open(str(rrd))
        time.sleep(2.0)  # let the recording and its blueprint settle
        viewer.set_time("time", duration=at_s, play_state="paused")
        time.sleep(1.0)
        png.parent.mkdir(parents=True, exist_ok=True)
        viewer.save_screenshot(str(png))
    finally:
        viewer.quit()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--replay", type=Path, help="an existing replay output to show")
    parser.add_argument("--time", type=float, help="seconds since the first tick "
                        "(default: the middle of the first prescient stretch)")
    parser.add_argument("--robot-side", choices=("simulated", "kinematic"), default="simulated")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "view.png")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        replay = args.replay or make_replay(Path(folder), args.robot_side)
        rrd = write_rrd(replay, Path(folder) / "view.rrd")
        at_s = args.time if args.time is not None else prescient_middle_s(replay)
        screenshot(rrd, args.out, at_s)
    print(f"wrote {args.out} (t = {at_s:.2f} s)")


if __name__ == "__main__":
    main()
