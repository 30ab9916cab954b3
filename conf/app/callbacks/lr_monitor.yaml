# The optimiser's learning rate per epoch, to the loggers.
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: epoch
