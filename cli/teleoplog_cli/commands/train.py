"""`teleoplog train`: learn the ProMP model of the prescient predictor from logs."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog_cli.options import BASIS_FUNCTIONS, PHASE_WIDTH, RIDGE, SPEED_M_S, output_file


@click.command("train")
@click.argument("logs", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--out", "-o", "out", required=True, callback=output_file,
              help="The model file to write (.npz).")
@click.option("--basis", "n_basis", type=BASIS_FUNCTIONS, default=25, show_default=True,
              help="Number m of radial basis functions per ProMP (S13).")
@click.option("--width", default=None, type=PHASE_WIDTH,
              help="Basis width in phase units [default: the centre spacing 1/(m-1)].")
@click.option("--ridge", type=RIDGE, default=1e-12, show_default=True,
              help="Ridge factor lambda (S15).")
@click.option("--joint-covariance", is_flag=True,
              help="Also learn the full cross-channel weight covariance.")
@click.option("--onset-speed", default=None, type=SPEED_M_S,
              help="End-effector speed (m/s) that marks a motion's onset [default: 0.02].")
@click.option("--task", default=None,
              help="The task of every log (instead of their metadata's, e.g. for logs "
                   "without a demonstration record).")
@click.option("--topic", default=OPERATOR_REFERENCE, show_default=True,
              help="The topic of the robot references to learn.")
def train(logs: tuple[Path, ...], out: Path, n_basis: int, width: float | None, ridge: float,
          joint_covariance: bool, onset_speed: float | None, task: str | None,
          topic: str) -> None:
    """Train the ProMP model on demonstration LOGS (MCAP files or directories of them)."""
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp import SegmentationConfig, TrainConfig, train_model

    segmentation = (SegmentationConfig(speed_threshold=onset_speed) if onset_speed is not None
                    else SegmentationConfig())
    config = TrainConfig(n_basis=n_basis, width=width, ridge=ridge,
                         joint_covariance=joint_covariance, segmentation=segmentation)
    demonstrations = load_demonstrations(list(logs), topic=topic, task=task)
    model = train_model(demonstrations, config)
    model.save(out)
    for task in model.tasks:
        click.echo(f"{task.name}: {task.n_demonstrations} demonstrations, mean duration "
                   f"{task.mean_duration_s:.2f} s, alpha {task.alphas.min():.3f}-"
                   f"{task.alphas.max():.3f}")
    click.echo(f"wrote {out} ({len(model.tasks)} tasks, {len(model.channels)} channels, "
               f"m={model.basis.n_basis})")


COMMANDS = [train]
