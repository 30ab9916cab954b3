"""The `graspal` command's entry point: `graspal --version`, the subcommands (`graspal report …`,
`graspal evaluate …`, `graspal learnability …`), else the Hydra app (graspal.app.cli).

Signals are graspal's before the command's modules load: until the command's own work begins (the
subcommand's module and the Hydra app's libraries are loaded) and once it has ended, SIGINT and SIGTERM
end the process at once with their documented exits (graspal.core.signals). A subcommand's `--help` loads
neither Hydra nor torch.
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import version
from pathlib import Path

from graspal.core.signals import Interrupted, end_by, exit_at_once, held_at_exit, raise_interrupted

VERSION_FLAGS = (["--version"], ["-V"])


def _bare_word(arg: str) -> bool:
    """An argument that is neither a flag, nor an override (``key=value``, ``+key=…``, ``~key``)."""
    return not arg.startswith(("-", "+", "~")) and "=" not in arg


def subcommand(name: str, argv: list[str]) -> int:
    """Run ``graspal <name> argv``; refused input is one line and exit 2, a signal its exit code."""
    from graspal.core.atomic import disk_error
    from graspal.core.errors import InputError
    from graspal.app.help import SUBCOMMANDS

    run = importlib.import_module(SUBCOMMANDS[name].module).main
    raise_interrupted()
    try:
        return int(run(argv))
    except (InputError, OSError) as err:
        print(f"graspal {name}: {disk_error(Path('.'), err) if isinstance(err, OSError) else err}", file=sys.stderr)
        return 2
    except Interrupted as stop:
        print(f"graspal {name}: interrupted by {stop.name}", file=sys.stderr)
        return 128 + stop.signum


def command(argv: list[str]) -> int:
    """The command line's exit status (the Hydra app exits by itself)."""
    from graspal.app.help import SUBCOMMANDS, not_a_subcommand

    if argv in VERSION_FLAGS:  # graspal's, not Hydra's (Hydra's --version names Hydra)
        print(f"graspal {version('graspal')} (Hydra {version('hydra-core')})")
        return 0
    if argv and argv[0] in SUBCOMMANDS:
        return subcommand(argv[0], argv[1:])
    if argv and _bare_word(argv[0]):
        print(f"graspal: {not_a_subcommand(argv[0])}", file=sys.stderr)
        return 2
    from graspal.app.cli import main as app

    app(argv)
    return 0


def main() -> None:
    """Run the command with SIGINT and SIGTERM as its documented exits from its first import to its last line."""
    exit_at_once()
    held_at_exit()
    try:
        try:
            sys.exit(command(sys.argv[1:]))
        finally:
            exit_at_once()
    except Interrupted as stop:  # a signal as the command ended, before exit_at_once took over: the same exit
        end_by(stop)


if __name__ == "__main__":
    main()
