"""The `graspal` subcommands beside the Hydra app, one module each with ``main(argv) -> int``: ``report``,
``evaluate`` and ``learnability`` (graspal.app.help lists them; their ``--help`` loads neither Hydra nor torch)."""
