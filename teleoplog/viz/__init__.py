"""Rerun views of replay outputs (`teleoplog view`): robot meshes, overlays, predictor state."""

from teleoplog.viz.recording import ViewResult, default_rrd_path, write_rrd, write_view
from teleoplog.viz.replay_data import ReplayData, read_replay

__all__ = ["ReplayData", "ViewResult", "default_rrd_path", "read_replay", "write_rrd",
           "write_view"]
