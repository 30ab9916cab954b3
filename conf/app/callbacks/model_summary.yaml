# The network's layers and parameter counts, printed when training starts.
model_summary:
  _target_: lightning.pytorch.callbacks.ModelSummary
  max_depth: 2
