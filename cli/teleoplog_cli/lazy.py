"""A click group whose commands are imported only when they are used.

``teleoplog --help`` lists the commands from their light modules (click and options
only), and ``teleoplog COMMAND`` imports that command's module alone; the heavy stacks
(numpy, MCAP, pinocchio, MuJoCo, Rerun, ...) are imported inside the command functions.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping

import click

COMMANDS_PACKAGE = "teleoplog_cli.commands"


class LazyGroup(click.Group):
    """A group with ``lazy_commands``: command name -> the module (under
    :mod:`teleoplog_cli.commands`) whose list ``attribute`` holds a command of that name.
    Commands added the usual way (``@group.command()``) work beside them."""

    def __init__(self, *args, lazy_commands: Mapping[str, str] | None = None,
                 attribute: str = "COMMANDS", **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.lazy_commands = dict(lazy_commands or {})
        self.attribute = attribute

    def list_commands(self, ctx: click.Context) -> list[str]:  # noqa: D102
        return sorted({*super().list_commands(ctx), *self.lazy_commands})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:  # noqa: D102
        if cmd_name not in self.commands and cmd_name in self.lazy_commands:
            self.add_command(self.load(cmd_name))
        return super().get_command(ctx, cmd_name)

    def load(self, name: str) -> click.Command:
        """Import the module of the lazy command ``name`` and return the command."""
        module_name = f"{COMMANDS_PACKAGE}.{self.lazy_commands[name]}"
        module = importlib.import_module(module_name)
        for command in getattr(module, self.attribute, []):
            if command.name == name:
                return command
        raise LookupError(f"{module_name}.{self.attribute} has no command {name!r}")
