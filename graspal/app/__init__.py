"""The run floor, the only one that imports Hydra or OmegaConf: config schemas and plugin discovery (``schema``,
``plugins``, ``builtin_options``, ``config``, ``targets``, ``loggers``, ``trainer_groups``), the run directory
(``rundir``, ``job_dirs``, ``sweep_lock``), the stages and their orchestration (``stage``, ``stages``,
``orchestrator``), the report (``report``), the command lines (``cli``, ``help``, ``commands``) and the Python
API (``api``). ``conf`` is Hydra's primary config (the repository's ``conf/``)."""
