"""The LSTM baseline of Appendix IV-H (needs the optional ``lstm`` extra: PyTorch).

As in the paper: one small LSTM per predicted coordinate (10 hidden units), trajectories
sub-sampled from 100 Hz to 10 Hz, the previous k steps in and the next k steps out for a
horizon of k / 10 Hz (k = 10 for 1 s, 20 for 2 s), the Adam optimiser, mini-batches of 16,
100 epochs, the mean squared error, and 10 networks trained with different seeds, on the
whole training set (every task). The point predicted h ahead is the last output.

Choices the paper leaves open: a sequence of k scalars is fed to the LSTM and a linear
layer maps its last hidden state to the k outputs; training windows start at the motions'
10 Hz prediction times (as in the evaluation: :mod:`teleoplog.analysis.grid`); with
``relative`` (default) the inputs and outputs are taken relative to the last input and
divided by the spread of the h-ahead change (a translation-invariant forecaster, which
helps a 10-unit network generalise across tasks), otherwise they are standardised by the
channel's mean and standard deviation; learning rate 1e-3 (Adam's default).

For speed the S x C independent networks (S seeds, C coordinates) are trained together as
one batched LSTM: each network has its own weights, its own mini-batches and its own loss,
and Adam's update is element-wise, so this is the same as training them one by one. The
cell is the standard one (gates i, f, g, o, as ``torch.nn.LSTM``). Training runs on one
thread, seeded (weights from ``torch.Generator(seed)``, batch order from
``numpy.random.default_rng(seed)``): the same data and seeds give the same networks.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog import strict_json
from teleoplog.analysis.grid import history_windows, prediction_grid, sample_period_s, ticks
from teleoplog.analysis.motions import EvalMotion
from teleoplog.errors import ConfigError, ModelError
from teleoplog.files.atomic import save_npz_atomically

LSTM_MISSING = ("LSTM skipped: PyTorch is not installed (pip install 'teleoplog[lstm]', "
                "or pip install torch)")
SCALE_FLOOR = 1e-4
FORMAT_NAME = "teleoplog-lstm-baseline"


def torch_available() -> bool:
    """Whether the optional PyTorch dependency is importable."""
    return importlib.util.find_spec("torch") is not None


@dataclass(frozen=True)
class LSTMConfig:
    """The LSTM baseline's settings; the defaults are the paper's (Appendix IV-H)."""

    hidden: int = 10
    rate_hz: float = 10.0
    epochs: int = 100
    batch_size: int = 16
    n_seeds: int = 10
    first_seed: int = 0
    learning_rate: float = 1e-3
    relative: bool = True

    def __post_init__(self) -> None:
        if self.hidden < 1 or self.epochs < 1 or self.batch_size < 1 or self.n_seeds < 1:
            raise ConfigError("the LSTM's hidden units, epochs, batch size and seeds must be "
                              "at least 1")
        if not self.rate_hz > 0 or not self.learning_rate > 0:
            raise ConfigError("the LSTM's rate and learning rate must be positive")

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(range(self.first_seed, self.first_seed + self.n_seeds))

    def steps(self, horizon_s: float) -> int:
        """k: the steps in (and out) for a horizon."""
        return max(int(round(horizon_s * self.rate_hz)), 1)


def training_windows(motions: Sequence[EvalMotion], columns: Sequence[int], horizon_s: float,
                     config: LSTMConfig) -> tuple[np.ndarray, np.ndarray]:
    """(inputs, targets), each [N, k, C]: the previous k and next k samples at 10 Hz around
    every prediction time of every motion."""
    k = config.steps(horizon_s)
    inputs, targets = [], []
    for motion in motions:
        values = motion.values[:, list(columns)]
        step = ticks(1.0 / config.rate_hz, sample_period_s(motion.stamps_ns))
        grid = prediction_grid(motion, k * step * sample_period_s(motion.stamps_ns),
                               1.0 / config.rate_hz)
        if len(grid.times) == 0:
            continue
        inputs.append(history_windows(values, grid.times, k, step))
        targets.append(history_windows(values, grid.times + k * step, k, step))
    if not inputs:
        raise ConfigError(f"no training motion is longer than the {horizon_s} s horizon")
    return np.concatenate(inputs), np.concatenate(targets)


def _normalisation(inputs: np.ndarray, targets: np.ndarray,
                   relative: bool) -> tuple[np.ndarray, np.ndarray]:
    """(offset, scale) per channel [C] (the offset is unused when relative)."""
    if relative:
        change = targets[:, -1, :] - inputs[:, -1, :]
        return np.zeros(inputs.shape[2]), np.maximum(change.std(axis=0), SCALE_FLOOR)
    both = np.concatenate([inputs, targets], axis=1)
    return both.mean(axis=(0, 1)), np.maximum(both.std(axis=(0, 1)), SCALE_FLOOR)


def _normalise(windows: np.ndarray, anchor: np.ndarray, offset: np.ndarray,
               scale: np.ndarray, relative: bool) -> np.ndarray:
    """[N, k, C] -> [C, N, k] normalised; ``anchor`` [N, C] is the last input."""
    shifted = windows - (anchor[:, None, :] if relative else offset)
    return np.transpose(shifted / scale, (2, 0, 1))


class _Threads:
    """Run torch on one thread (determinism and fairness on a shared machine)."""

    def __enter__(self):
        import torch

        self.torch = torch
        self.previous = torch.get_num_threads()
        torch.set_num_threads(1)
        return torch

    def __exit__(self, *exc) -> None:
        self.torch.set_num_threads(self.previous)


def _init_params(torch, n_channels: int, seeds: Sequence[int], hidden: int,
                 k: int) -> dict[str, Any]:
    """Weights as torch.nn.LSTM / nn.Linear initialise them: U(-1/sqrt(H), 1/sqrt(H)).

    Model m = seed index * C + channel; each seed's generator draws its channels' weights.
    """
    bound = 1.0 / np.sqrt(hidden)
    shapes = {"w_ih": (4 * hidden,), "w_hh": (4 * hidden, hidden), "b_ih": (4 * hidden,),
              "b_hh": (4 * hidden,), "w_out": (k, hidden), "b_out": (k,)}
    per_model: dict[str, list] = {name: [] for name in shapes}
    for seed in seeds:
        generator = torch.Generator().manual_seed(int(seed))
        for _ in range(n_channels):
            for name, shape in shapes.items():
                draw = torch.rand(shape, generator=generator, dtype=torch.float32)
                per_model[name].append(draw * (2 * bound) - bound)
    return {name: torch.stack(values).requires_grad_(True)
            for name, values in per_model.items()}


def _forward(torch, params: dict[str, Any], x):
    """The batched LSTM: x [M, B, k_in] -> outputs [M, B, k_out] (gates i, f, g, o)."""
    n_models, batch, steps = x.shape
    hidden = params["w_hh"].shape[2]
    h = x.new_zeros((n_models, batch, hidden))
    c = x.new_zeros((n_models, batch, hidden))
    w_hh_t = params["w_hh"].transpose(1, 2)
    bias = (params["b_ih"] + params["b_hh"])[:, None, :]
    w_ih = params["w_ih"][:, None, :]
    for t in range(steps):
        gates = torch.baddbmm(bias + x[:, :, t, None] * w_ih, h, w_hh_t)
        i, f, g, o = gates.chunk(4, dim=2)
        c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
        h = torch.sigmoid(o) * torch.tanh(c)
    return torch.baddbmm(params["b_out"][:, None, :], h, params["w_out"].transpose(1, 2))


@dataclass
class LSTMBaseline:
    """Trained LSTMs for one horizon: S seeds x C coordinates."""

    horizon_s: float
    channels: tuple[str, ...]
    config: LSTMConfig
    params: dict[str, np.ndarray]
    offset: np.ndarray
    scale: np.ndarray
    final_loss: np.ndarray
    """float [S, C]: the training MSE (normalised units) of the last epoch."""

    @property
    def steps(self) -> int:
        return self.config.steps(self.horizon_s)

    def predict(self, histories: np.ndarray) -> np.ndarray:
        """The point h ahead from histories [N, k, C] (10 Hz, ending at t): [S, N, C]."""
        k = self.steps
        if histories.ndim != 3 or histories.shape[1:] != (k, len(self.channels)):
            raise ConfigError(f"LSTM histories must be [N, {k}, {len(self.channels)}], got "
                              f"{histories.shape}")
        n_seeds, n_channels = self.config.n_seeds, len(self.channels)
        anchor = histories[:, -1, :]
        x = _normalise(histories, anchor, self.offset, self.scale, self.config.relative)
        with _Threads() as torch:
            params = {name: torch.from_numpy(value) for name, value in self.params.items()}
            batch = torch.from_numpy(np.tile(x, (n_seeds, 1, 1)).astype(np.float32))
            with torch.no_grad():
                out = _forward(torch, params, batch)[:, :, -1].numpy().astype(np.float64)
        out = out.reshape(n_seeds, n_channels, -1) * self.scale[None, :, None]
        base = anchor.T[None] if self.config.relative else self.offset[None, :, None]
        return np.transpose(out + base, (0, 2, 1))

    # ------------------------------------------------------------ file (numpy, no pickle)
    def save(self, path: Path) -> None:
        """Write to an .npz file atomically."""
        path = Path(path)
        header = {"format": FORMAT_NAME, "horizon_s": self.horizon_s,
                  "channels": list(self.channels), "config": asdict(self.config)}
        arrays = {f"param_{k}": v for k, v in self.params.items()}
        arrays.update(offset=self.offset, scale=self.scale, final_loss=self.final_loss,
                      header=np.array(json.dumps(header)))
        save_npz_atomically(path, arrays)

    @classmethod
    def load(cls, path: Path) -> LSTMBaseline:
        """Read a file written by :meth:`save`."""
        try:
            with np.load(path, allow_pickle=False) as archive:
                arrays = {name: archive[name] for name in archive.files}
            header = strict_json.loads(str(arrays.pop("header")[()]))
            if header.get("format") != FORMAT_NAME:
                raise ModelError(f"{path}: not an LSTM baseline file")
            params = {k[len("param_"):]: v for k, v in arrays.items() if k.startswith("param_")}
            return cls(float(header["horizon_s"]), tuple(header["channels"]),
                       LSTMConfig(**header["config"]), params, arrays["offset"],
                       arrays["scale"], arrays["final_loss"])
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise ModelError(f"{path}: unreadable LSTM baseline ({error})") from None


def train_lstm(motions: Sequence[EvalMotion], channels: Sequence[str], horizon_s: float,
               config: LSTMConfig | None = None,
               progress: Callable[[int, int], None] | None = None) -> LSTMBaseline:
    """Train the S x C LSTMs of one horizon on the training motions (Appendix IV-H)."""
    if not torch_available():
        raise ConfigError(LSTM_MISSING)
    config = config or LSTMConfig()
    channels = tuple(channels)
    columns = [motions[0].channels.index(c) for c in channels]
    inputs, targets = training_windows(motions, columns, horizon_s, config)
    offset, scale = _normalisation(inputs, targets, config.relative)
    anchor = inputs[:, -1, :]
    x_all = _normalise(inputs, anchor, offset, scale, config.relative).astype(np.float32)
    y_all = _normalise(targets, anchor, offset, scale, config.relative).astype(np.float32)
    n, k = x_all.shape[1], x_all.shape[2]
    seeds, n_channels = config.seeds, len(channels)
    generators = [np.random.default_rng(seed) for seed in seeds]
    final = np.zeros((len(seeds), n_channels))
    with _Threads() as torch:
        params = _init_params(torch, n_channels, seeds, config.hidden, k)
        optimiser = torch.optim.Adam(list(params.values()), lr=config.learning_rate)
        x_t, y_t = torch.from_numpy(x_all), torch.from_numpy(y_all)       # [C, N, k]
        channel_index = torch.arange(n_channels).repeat(len(seeds))[:, None]  # [M, 1]
        for epoch in range(config.epochs):
            orders = np.stack([g.permutation(n) for g in generators])       # [S, N]
            losses = torch.zeros(len(seeds) * n_channels)
            for start in range(0, n, config.batch_size):
                rows = torch.from_numpy(np.repeat(orders[:, start:start + config.batch_size],
                                                  n_channels, axis=0))    # [M, B]
                x = x_t[channel_index, rows]                                 # [M, B, k]
                y = y_t[channel_index, rows]
                loss = ((_forward(torch, params, x) - y) ** 2).mean(dim=(1, 2))
                optimiser.zero_grad()
                loss.sum().backward()
                optimiser.step()
                losses += loss.detach() * rows.shape[1]
            final = (losses / n).numpy().reshape(len(seeds), n_channels)
            if progress:
                progress(epoch + 1, config.epochs)
        trained = {name: value.detach().numpy().copy() for name, value in params.items()}
    return LSTMBaseline(float(horizon_s), channels, config, trained, offset, scale,
                        final.astype(np.float64))


def training_key(motions: Sequence[EvalMotion], channels: Sequence[str], horizon_s: float,
                 config: LSTMConfig) -> str:
    """A digest of what decides the trained networks (data, channels, horizon, settings)."""
    digest = hashlib.sha256()
    digest.update(json.dumps({"channels": list(channels), "horizon_s": horizon_s,
                              "config": asdict(config), "format": FORMAT_NAME},
                             sort_keys=True).encode())
    for motion in motions:
        digest.update(np.ascontiguousarray(motion.stamps_ns).tobytes())
        digest.update(np.ascontiguousarray(motion.values).tobytes())
        digest.update(f"{motion.onset}:{motion.end}".encode())
    return digest.hexdigest()[:16]


def trained_lstm(motions: Sequence[EvalMotion], channels: Sequence[str], horizon_s: float,
                 config: LSTMConfig, cache_dir: Path | None = None,
                 progress: Callable[[int, int], None] | None = None) -> LSTMBaseline:
    """The trained LSTMs, from ``cache_dir`` when trained before on the same data."""
    path = None
    if cache_dir is not None:
        key = training_key(motions, channels, horizon_s, config)
        path = Path(cache_dir) / f"lstm_{horizon_s:g}s_{key}.npz"
        if path.is_file():
            return LSTMBaseline.load(path)
    baseline = train_lstm(motions, channels, horizon_s, config, progress)
    if path is not None:
        baseline.save(path)
    return baseline
