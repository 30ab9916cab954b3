# <run>/logs/csv/metrics.csv and hparams.yaml: every stage's figures, the losses per epoch and step, the
# query curve; appended by each invocation on the run. Combine loggers with logger=[csv,tensorboard].
csv:
  _target_: graspal.app.loggers.CSVLogger   # Lightning's CSVLogger, appending instead of deleting earlier rows
  save_dir: csv                         # under <run>/logs/ when relative
  name: ""
  version: ""
