# MLflow, a local file store: <run>/logs/mlflow/ (view with `mlflow ui --backend-store-uri <run>/logs/mlflow`).
# Needs pip install 'graspal[mlflow]'.
mlflow:
  _target_: lightning.pytorch.loggers.MLFlowLogger
  save_dir: mlflow                      # under <run>/logs/ when relative; used as tracking_uri file:<save_dir>
  tracking_uri: null
  experiment_name: ${task_name}
  run_name: null
