"""`teleoplog train`: learn the ProMP model of the prescient predictor from logs."""

from __future__ import annotations

import importlib
from pathlib import Path

import click

from teleoplog.errors import ConfigError


def expand_log_paths(paths: tuple[Path, ...]) -> list[Path]:
    """Files as given; directories replaced by the .mcap files under them (sorted)."""
    found: list[Path] = []
    for path in paths:
        if path.is_dir():
            logs = sorted(path.rglob("*.mcap"))
            if not logs:
                raise ConfigError(f"no .mcap log under {path}")
            found.extend(logs)
        else:
            found.append(path)
    return found


def _log_layer_loader():
    """The log layer's ``load_demonstrations(paths) -> list[Demonstration]``."""
    for module in ("teleoplog.data.demo_logs", "teleoplog.data.demonstrations"):
        try:
            return importlib.import_module(module).load_demonstrations
        except (ImportError, AttributeError):
            continue
    raise ConfigError("this build has no log layer (teleoplog.data) to read demonstration "
                      "logs")


@click.command("train")
@click.argument("logs", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option("--out", "-o", "out", required=True, type=click.Path(path_type=Path),
              help="The model file to write (.npz).")
@click.option("--basis", "n_basis", default=25, show_default=True,
              help="Number m of radial basis functions per ProMP (S13).")
@click.option("--width", default=None, type=float,
              help="Basis width in phase units [default: the centre spacing 1/(m-1)].")
@click.option("--ridge", default=1e-12, show_default=True, help="Ridge factor lambda (S15).")
@click.option("--joint-covariance", is_flag=True,
              help="Also learn the full cross-channel weight covariance.")
@click.option("--onset-speed", default=None, type=float,
              help="End-effector speed (m/s) that marks a motion's onset [default: 0.05].")
def train(logs: tuple[Path, ...], out: Path, n_basis: int, width: float | None, ridge: float,
          joint_covariance: bool, onset_speed: float | None) -> None:
    """Train the ProMP model on demonstration LOGS (MCAP files or directories of them)."""
    from teleoplog.promp import SegmentationConfig, TrainConfig, train_model

    load_demonstrations = _log_layer_loader()
    segmentation = (SegmentationConfig(speed_threshold=onset_speed) if onset_speed is not None
                    else SegmentationConfig())
    config = TrainConfig(n_basis=n_basis, width=width, ridge=ridge,
                         joint_covariance=joint_covariance, segmentation=segmentation)
    demonstrations = load_demonstrations(expand_log_paths(logs))
    model = train_model(demonstrations, config)
    model.save(out)
    for task in model.tasks:
        click.echo(f"{task.name}: {task.n_demonstrations} demonstrations, mean duration "
                   f"{task.mean_duration_s:.2f} s, alpha {task.alphas.min():.3f}-"
                   f"{task.alphas.max():.3f}")
    click.echo(f"wrote {out} ({len(model.tasks)} tasks, {len(model.channels)} channels, "
               f"m={model.basis.n_basis})")


COMMANDS = [train]
