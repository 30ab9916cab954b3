"""The `graspal` command's entry point: signals are graspal's before the command's modules load."""

from __future__ import annotations

from graspal.signals import exit_at_once


def main() -> None:
    """Run the command (graspal.cli, which takes the signals over once it is loaded) with SIGINT and SIGTERM as
    its documented exits from its first import to its last line."""
    exit_at_once()
    try:
        from graspal.cli import main as command

        command()
    finally:
        exit_at_once()


if __name__ == "__main__":
    main()
