# Weights & Biases, offline: <run>/logs/wandb/ (upload later with `wandb sync`). Needs pip install 'graspal[wandb]'.
wandb:
  _target_: lightning.pytorch.loggers.WandbLogger
  save_dir: .                           # under <run>/logs/ when relative
  offline: true
  project: graspal
  name: ${task_name}
  tags: ${tags}
  log_model: false
