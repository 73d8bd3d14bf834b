"""The ``tractive`` command line (typer + rich): the entry point ``main`` and the root options.

Every command has ``--json``. Options take quantities with units (``50km/h``, ``12t``, ``5%``).
Bad input prints one line naming the field and the allowed range, and exits with code 2.
"""

from __future__ import annotations

import sys
from typing import Annotated, Any

import typer

import tractive.cli.accel
import tractive.cli.capacity
import tractive.cli.flow
import tractive.cli.importing
import tractive.cli.microsim
import tractive.cli.serve
import tractive.cli.study
import tractive.cli.trips  # noqa: F401  (register their commands)
from tractive._progress import on_first_compile
from tractive.cli.common import _state, _warnings, app, report_error

__all__ = ["app", "main"]


@app.callback()
def _root(
    debug: Annotated[
        bool, typer.Option("--debug", help="Show the full traceback of an internal error.")
    ] = False,
) -> None:
    """Global options (before the command)."""


def _show_warning(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
    from tractive.errors import warning_line

    text = warning_line(message)
    if text not in _warnings:
        _warnings.append(text)
        typer.echo(f"warning: {text}", err=True)


def main(argv: list[str] | None = None) -> None:
    """Console entry point: runs a command and turns every failure into one line and an exit
    code (see ``tractive --help``); ``--debug`` anywhere shows the traceback of a bug."""
    import warnings

    from typer._click.exceptions import ClickException, NoArgsIsHelpError

    args = list(sys.argv[1:] if argv is None else argv)
    _state["debug"] = "--debug" in args
    _state["json"] = "--json" in args
    args = [a for a in args if a != "--debug"]
    _warnings.clear()
    warnings.showwarning = _show_warning
    on_first_compile(lambda: typer.echo("compiling kernels (first run only)…", err=True))
    warnings.simplefilter("default")
    try:
        code = app(args=args, prog_name="tractive", standalone_mode=False)
    except typer.Exit as exc:
        code = exc.exit_code
    except NoArgsIsHelpError as exc:
        typer.echo(exc.format_message())
        code = 0
    except ClickException as exc:
        msg = " ".join(exc.format_message().split())
        param = getattr(exc, "param", None)
        field = getattr(param, "name", None) or getattr(exc, "option_name", None)
        if field is None and msg.startswith("No such command"):
            field = "command"
        report_error(field, msg, "usage")
        code = 2
    except typer.Abort:
        typer.echo("error: interrupted", err=True)
        code = 130
    except KeyboardInterrupt:
        typer.echo("error: interrupted", err=True)
        code = 130
    except Exception as exc:
        if _state["debug"]:
            raise
        text = " ".join(str(exc).split()) or "(no message)"
        report_error(
            None,
            f"internal error: {type(exc).__name__}: {text} — rerun with --debug for the traceback",
            "internal",
        )
        code = 1
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
