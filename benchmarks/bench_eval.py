"""Cost of the evaluation's heavy parts: the LSTM baseline's training and the ProMP
forecasts of Fig. S7/S8.

- ``lstm_epoch_60_networks``: one epoch of the paper's LSTM setting (10 seeds x 6 hand
  coordinates, 10 hidden units, k = 10, mini-batches of 16) on as many windows as the
  sample Multiple Tasks training set gives, with our batched LSTM; the peer trains the 60
  ``torch.nn.LSTM`` + ``nn.Linear`` networks one after the other (one epoch each, the
  same batches), as a straightforward implementation would.
- ``promp_forecast``: one Fig. S7/S8 forecast (recognise, estimate alpha, condition on
  every sample since the onset, predict 2 points) on a sample motion, in ms.

Run: ``.venv/bin/python benchmarks/bench_eval.py [--quick]`` (needs PyTorch for the
LSTM rows). One torch thread, CPU time of the process.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
N_WINDOWS = 3000
"""About the windows of the sample Multiple Tasks training set at 1 s (54 motions)."""


def _cpu(function, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        function()
        best = min(best, time.process_time() - start)
    return best


def _lstm_rows(quick: bool) -> list[dict]:
    try:
        import torch
    except ImportError:
        return []
    from teleoplog.analysis.lstm import _forward, _init_params

    torch.set_num_threads(1)
    k, hidden, seeds, channels = 10, 10, 10, 6
    n = N_WINDOWS // (10 if quick else 1)
    rng = np.random.default_rng(0)
    x = torch.from_numpy(rng.standard_normal((channels, n, k)).astype(np.float32))
    y = torch.from_numpy(rng.standard_normal((channels, n, k)).astype(np.float32))
    orders = np.stack([rng.permutation(n) for _ in range(seeds)])

    def ours() -> None:
        params = _init_params(torch, channels, range(seeds), hidden, k)
        optimiser = torch.optim.Adam(list(params.values()), lr=1e-3)
        index = torch.arange(channels).repeat(seeds)[:, None]
        for start in range(0, n, 16):
            rows = torch.from_numpy(np.repeat(orders[:, start:start + 16], channels, axis=0))
            loss = ((_forward(torch, params, x[index, rows]) - y[index, rows]) ** 2).mean(
                dim=(1, 2))
            optimiser.zero_grad()
            loss.sum().backward()
            optimiser.step()

    def peer() -> None:
        for seed in range(seeds):
            for c in range(channels):
                torch.manual_seed(seed)
                lstm, head = torch.nn.LSTM(1, hidden, batch_first=True), torch.nn.Linear(
                    hidden, k)
                optimiser = torch.optim.Adam([*lstm.parameters(), *head.parameters()],
                                             lr=1e-3)
                for start in range(0, n, 16):
                    rows = torch.from_numpy(orders[seed, start:start + 16])
                    _, (h, _) = lstm(x[c, rows][..., None])
                    loss = ((head(h[-1]) - y[c, rows]) ** 2).mean()
                    optimiser.zero_grad()
                    loss.backward()
                    optimiser.step()

    repeat = 1 if quick else 2
    value, reference = _cpu(ours, repeat), _cpu(peer, repeat)
    return [{"name": f"lstm_epoch_60_networks_{n}_windows", "value": value, "unit": "s",
             "peer": "torch.nn.LSTM one network at a time", "speedup": reference / value}]


def _forecast_rows(quick: bool) -> list[dict]:
    from teleoplog.analysis.forecast import ProMPForecaster
    from teleoplog.analysis.motions import load_test_motions
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp.training import train_model

    logs = ROOT / "sample_logs" / "multiple-tasks"
    model = train_model(load_demonstrations([logs / "train"]))
    motions, _ = load_test_motions([logs / "test" / "pick_low"], model.channels,
                                   model.segmentation)
    forecaster = ProMPForecaster(model)
    t_s, values = motions[0].segment()
    half = len(t_s) // 2
    calls = 5 if quick else 30

    def forecast() -> None:
        for _ in range(calls):
            forecaster.forecast(t_s[:half], values[:half], t_s[half:half + 2])

    return [{"name": "promp_forecast_half_motion", "value": _cpu(forecast) / calls * 1e3,
             "unit": "ms", "peer": None, "speedup": None}]


def run(quick: bool) -> list[dict]:
    """The benchmark's figures: name, value, unit, peer, speedup (peer time / ours)."""
    return _lstm_rows(quick) + _forecast_rows(quick)


if __name__ == "__main__":
    sys.path[:0] = [str(ROOT), str(ROOT / "cli")]
    for row in run("--quick" in sys.argv):
        speedup = "" if row["speedup"] is None else f"  x{row['speedup']:.1f} vs {row['peer']}"
        print(f"{row['name']:45s} {row['value']:10.3f} {row['unit']}{speedup}")
