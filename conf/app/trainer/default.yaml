# The train stage's Lightning Trainer (lightning-hydra-template's manner): the lightning.pytorch.Trainer
# arguments a user sets, each with Lightning's default (null where Lightning's is None) unless graspal
# chooses another, so that any of them overrides without `+`: trainer.gradient_clip_val=1.0,
# trainer.deterministic=true, trainer.precision=bf16-mixed. Those graspal sets itself (loggers, callbacks,
# checkpoints, one validation per epoch, one process on one device: graspal.training.trainer.OWNED) are
# refused. Presets: trainer=cpu, trainer=gpu.
_target_: lightning.pytorch.Trainer
max_epochs: 250                     # passes over the training set (Wong et al. 2016 §IV: validation accuracy levels off by 250)
accelerator: ${fabric.accelerator}  # the train stage's device: the run's (fabric.accelerator) unless trainer=cpu|gpu
precision: ${fabric.precision}      # e.g. 32-true, 16-mixed, bf16-mixed
log_every_n_steps: 10               # how often the step losses reach the loggers (Lightning: 50)
enable_model_summary: false         # Lightning's table of the network's layers (callbacks=model_summary for depth)
accumulate_grad_batches: 1          # sum the gradients of this many batches before each optimiser step
gradient_clip_val: null             # clip gradients at this value (null: never)
gradient_clip_algorithm: null       # "norm" (Lightning's when null) or "value"
deterministic: null                 # true: deterministic algorithms only ("warn": warn where one is not)
benchmark: null                     # cudnn.benchmark (null: as torch has it)
inference_mode: true                # validation under torch.inference_mode rather than no_grad
detect_anomaly: false               # torch's autograd anomaly detection (slow)
limit_train_batches: null           # train on this share (float) or number (int) of batches per epoch; null: all
overfit_batches: 0.0                # train and validate on this share or number of training batches (a check)
profiler: null                      # simple, advanced or pytorch: time each hook
sync_batchnorm: false
reload_dataloaders_every_n_epochs: 0
