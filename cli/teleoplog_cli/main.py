"""Entry point of the `teleoplog` command: one click group, commands discovered by module.

Every module in :mod:`teleoplog_cli.commands` exposes ``COMMANDS``, a list of click
commands (or groups) added to the top-level group. A :class:`TeleoplogError` raised by
the library becomes one line on stderr and exit code 2.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
import warnings

import click

from teleoplog import __version__
from teleoplog.errors import TeleoplogError
from teleoplog_cli import commands


class TeleoplogGroup(click.Group):
    """A click group that turns the library's errors into one line and exit code 2."""

    def invoke(self, ctx: click.Context):  # noqa: D102
        try:
            return super().invoke(ctx)
        except TeleoplogError as error:
            click.echo(f"teleoplog: error: {error}", err=True)
            ctx.exit(2)
        except click.UsageError as error:
            click.echo(f"teleoplog: error: {error.format_message()}", err=True)
            ctx.exit(2)
        except KeyboardInterrupt:
            click.echo("teleoplog: interrupted", err=True)
            ctx.exit(130)
        except OSError as error:  # any path: missing, too long, a loop, read-only, disk full...
            where = error.filename if error.filename is not None else "writing the output"
            click.echo(f"teleoplog: error: {error.strerror or error}: {where}", err=True)
            ctx.exit(2)


@click.group(cls=TeleoplogGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="teleoplog")
def cli() -> None:
    """Record, replay and analyse delayed humanoid teleoperation logs (MCAP, ROS 2 CDR)."""


def _register_commands() -> None:
    for module_info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{module_info.name}")
        for command in getattr(module, "COMMANDS", []):
            cli.add_command(command)


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    click.echo(f"teleoplog: warning: {message}", err=True)


_register_commands()
warnings.showwarning = _one_line_warning


def main() -> None:
    """Run the CLI (console script entry point)."""
    cli(prog_name="teleoplog")


if __name__ == "__main__":
    sys.exit(main())
