"""Prediction of the operator's reference across the delay.

One concept a module, each importing only the ones above it in this list:

- :mod:`~teleoplog.predict.preset_names`: the names of the presets (no numerical stack:
  the command line lists them at startup);
- :mod:`~teleoplog.predict.interface`: the predictor interface (modes, observations,
  outputs, :class:`~teleoplog.predict.interface.PredictorConfig`, packet hygiene);
- :mod:`~teleoplog.predict.blend`: policy blending and fallback (S27-S29);
- :mod:`~teleoplog.predict.baselines`: the delayed and constant-velocity predictors;
- :mod:`~teleoplog.predict.factory`: ``make_predictor`` (the ProMP predictor itself is
  :mod:`teleoplog.promp.prescient`, which uses the interface and the blending, never the
  factory);
- :mod:`~teleoplog.predict.presets`: ``--preset paper``'s options (predictor and IK).

This file imports nothing, so that importing one light module does not load the others.
"""
