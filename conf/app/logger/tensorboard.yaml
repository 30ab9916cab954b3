# <run>/logs/tensorboard/: view with `tensorboard --logdir <run>/logs`. Needs pip install 'graspal[tensorboard]'.
tensorboard:
  _target_: lightning.pytorch.loggers.TensorBoardLogger
  save_dir: tensorboard                 # under <run>/logs/ when relative
  name: ""
  version: ""
  default_hp_metric: true               # Lightning's: the HParams tab lists the run's config (hp_metric -1)
