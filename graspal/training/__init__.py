"""Training grasp networks (001 §II-C–§IV) and updating them per query (000 §IV-D).

- ``config``: TrainConfig, OptimizerConfig (001's RMSProp, 000's Adam), plain data
- ``data``: seeded batches over a graspal.core.pool.Pool, 001's frame subsampling, split by trial
- ``fit``: fit (a fresh Lightning Trainer per call)
- ``module``: the LightningModule (categorical cross-entropy)
- ``checkpoint``: load_weights, network_from_checkpoint (``weights_only=True``, signature checked)
- ``step``: one gradient step and the optimisers (build_optimizer; by name for the query's update, EE's look-ahead)
- ``predict``: probabilities, accuracy, 001 §III's K-frame trial decision
- ``evaluate``: 001 Table I per novel object, per-class accuracy, base-rate-normalised error
- ``inputs``: whether the inputs reach the network at a usable scale (001 §II-D), and its goal probes the camera
- ``trainer``: the Lightning Trainer with graspal's own settings (one process, one device)
- ``plot``: 001 Fig. 9, validation accuracy per epoch, as PNG
"""
