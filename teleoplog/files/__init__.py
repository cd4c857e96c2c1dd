"""Outputs that are whole or absent, one writer each, whatever ends the process.

- :mod:`~teleoplog.files.lock`: one advisory lock per output path (a second writer is
  refused, naming the holder);
- :mod:`~teleoplog.files.atomic`: files written beside their target, then renamed (never
  through a link, never left unfinished under the final name);
- :mod:`~teleoplog.files.signals`: SIGTERM raised like Ctrl-C, so the clean-ups run.

This file imports nothing (the command line imports ``signals`` at startup).
"""
