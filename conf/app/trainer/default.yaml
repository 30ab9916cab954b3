# The train stage's Lightning Trainer: any lightning.pytorch.Trainer argument but those graspal sets
# itself (graspal.training.trainer.OWNED: loggers, callbacks, checkpoints, one validation per epoch,
# one process on one device), e.g. trainer.gradient_clip_val=1.0 or trainer.deterministic=true.
_target_: lightning.pytorch.Trainer
max_epochs: 250                     # passes over the training set (001 §IV: validation accuracy levels off by 250)
accelerator: ${fabric.accelerator}  # the run's device, as its Fabric's
precision: ${fabric.precision}
log_every_n_steps: 10               # how often the step losses reach the loggers
enable_model_summary: false         # Lightning's table of the network's layers (callbacks=model_summary for depth)
