"""Entry point of the `teleoplog` command: one lazy click group.

The commands are imported only when used (:class:`~teleoplog_cli.lazy.LazyGroup`), so
that ``teleoplog --help`` and ``teleoplog COMMAND --help`` answer at once: a command
module imports click and its options at module level only, the library's heavy stacks
inside its command functions (tests/test_cli_startup.py checks it).

To add a command ``NAME``: write ``cli/teleoplog_cli/commands/MODULE.py`` with the click
command and ``COMMANDS = [command]`` at its end (heavy imports inside the function), and
add the line ``"NAME": "MODULE",`` to :data:`COMMAND_MODULES` below. A subcommand of
``batch`` or ``record`` goes into that group's own table the same way.

A :class:`TeleoplogError` raised by the library becomes one line on stderr and exit
code 2; Ctrl-C exits 130, SIGTERM 143.
"""

from __future__ import annotations

import sys
import warnings

import click

from teleoplog import __version__
from teleoplog.errors import TeleoplogError
from teleoplog.files.signals import TERMINATED_EXIT_CODE, Terminated, install_sigterm_handler
from teleoplog_cli.lazy import LazyGroup

COMMAND_MODULES: dict[str, str] = {
    # command name: its module in teleoplog_cli/commands/ (which lists it in COMMANDS)
    "batch": "batch",
    "cat": "cat",
    "demo": "replay",
    "diff": "diff",
    "eval": "eval",
    "golden": "golden",
    "import": "importers",
    "info": "info",
    "record": "record",
    "replay": "replay",
    "results": "eval",
    "retarget": "control",
    "simulate": "sim",
    "stream": "net",
    "track": "control",
    "train": "train",
    "view": "view",
}

KEY_DEPENDENCIES = ("pin", "proxsuite", "mujoco", "rerun-sdk", "mcap", "rosbags", "numpy",
                    "click")
"""The distributions whose versions `teleoplog --version` prints."""


class TeleoplogGroup(LazyGroup):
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
        except Terminated:  # SIGTERM, as Ctrl-C: everything unwound (teleoplog.files.signals)
            click.echo("teleoplog: terminated", err=True)
            ctx.exit(TERMINATED_EXIT_CODE)
        except KeyboardInterrupt:
            click.echo("teleoplog: interrupted", err=True)
            ctx.exit(130)
        except OSError as error:  # any path: missing, too long, a loop, read-only, disk full...
            where = error.filename if error.filename is not None else "writing the output"
            click.echo(f"teleoplog: error: {error.strerror or error}: {where}", err=True)
            ctx.exit(2)


def version_text() -> str:
    """teleoplog's version and its key dependencies' (from their installed metadata: not
    one of them is imported)."""
    from importlib import metadata

    lines = [f"teleoplog {__version__} (Python {sys.version.split()[0]})"]
    for name in KEY_DEPENDENCIES:
        try:
            lines.append(f"  {name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            lines.append(f"  {name} not installed")
    return "\n".join(lines)


def _print_version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    if value and not ctx.resilient_parsing:
        click.echo(version_text())
        ctx.exit()


@click.group(cls=TeleoplogGroup, lazy_commands=COMMAND_MODULES,
             context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True,
              callback=_print_version,
              help="Show the versions of teleoplog and its key dependencies and exit.")
def cli() -> None:
    """Record, replay and analyse delayed humanoid teleoperation logs (MCAP, ROS 2 CDR)."""


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    click.echo(f"teleoplog: warning: {message}", err=True)


warnings.showwarning = _one_line_warning


def main() -> None:
    """Run the CLI (console script entry point); SIGTERM is handled as Ctrl-C is."""
    install_sigterm_handler()
    cli(prog_name="teleoplog")


if __name__ == "__main__":
    sys.exit(main())
