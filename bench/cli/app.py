"""The ``bench`` application: every command, in the order ``bench --help`` lists them, the zoo and adversaries
groups, and ``main``, the entry point that turns every user error into one line on stderr and exit code 1."""
from __future__ import annotations

import sys

import typer

from bench.cli import attack, perf, play, report, reproduce, train
from bench.cli.display import console
from bench.core.errors import BenchError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="Adversarial-policy robustness benchmark.")
app.command("list")(train.list_cmd)
app.command()(train.run)
app.command()(attack.attack)
app.command("eval")(play.eval_cmd)
app.command()(play.versus)
app.command()(play.render)
app.command()(report.report)
app.command()(reproduce.reproduce)
app.command()(perf.perf)


def _mount_zoo() -> None:
    """The zoo group, where ``bench.zoo`` is installed (a checkout may leave it out)."""
    try:
        from bench.cli.zoo import zoo_app
    except ModuleNotFoundError as err:
        if err.name and err.name.startswith("bench.zoo"):
            return
        raise
    app.add_typer(zoo_app, name="zoo", help="Pretrained agent-zoo policies: import and fidelity.")


def _mount_adversaries() -> None:
    from bench.cli.adversaries import adversaries_app

    app.add_typer(adversaries_app, name="adversaries", help="Published adversaries: import and fidelity.")


def _mount_literature() -> None:
    from bench.cli.literature import literature_app

    app.add_typer(literature_app, name="literature", help="Defended victims from the literature: import and play.")


_mount_zoo()
_mount_adversaries()
_mount_literature()


def main() -> None:
    """Entry point: user errors become one line and exit code 1, never a traceback."""
    try:
        code = app(standalone_mode=False)  # typer turns Ctrl-C into Exit(130), which it *returns* here
        if code == 130:
            raise KeyboardInterrupt
        if isinstance(code, int) and code:
            sys.exit(code)
    except BenchError as err:
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        sys.exit(1)
    except (typer.Abort, KeyboardInterrupt):
        console.print("interrupted; completed iterations are checkpointed (rerun with --resume)")
        sys.exit(130)
    except typer.Exit as ex:
        sys.exit(ex.exit_code)
    except Exception as err:  # click usage errors arrive here in non-standalone mode
        if callable(getattr(err, "format_message", None)) and isinstance(getattr(err, "exit_code", None), int):
            # click's (or typer's vendored click's) usage errors: missing or malformed options, one line
            print(f"error: {' '.join(err.format_message().split())}", file=sys.stderr)
            sys.exit(err.exit_code)
        raise
