# @package _global_
# 000's protocol (Takahashi et al., §IV-C/D): a recorded dataset of 385 training trials and 127 on each set of
# novel objects (validation, sealed test, near twins; 000 has one set of 127), 20 frames per training trial
# and 10 pre-grasp frames per novel one; then six motivators × ten episodes, each from its own initial L,
# |U_s| = 200, N = 30, N_ε = 30, |U_e| = 64, B = 128, r_i = 0.03, M_G = 1, until |L| = 1000.
#   1. the dataset:  graspal +backend=pybullet +experiment=takahashi2018 stages=[collect,label,train]
#   2. the episodes: graspal -m +experiment=takahashi2018 from_run=<the run of step 1>
#   3. the report:   graspal report outputs/graspal/multirun/<date>/<time>
stages: [query]
backend:
  pregrasp_frames: 10     # 000 §IV-C: 10 samples per novel-object trial
collect:
  trials: 766
  novel_fraction: 0.4974  # 381 of 766 trials on novel objects, 127 per set
label:
  train_frames: 20
network:
  dropout: 0.5            # one network for every motivator; MEDO needs its dropout layer
  probes: {enabled: false} # 000's network: goals and head angle join the depth features, nothing more
train:                    # step 1 also measures the asymptote: the whole training set labelled (000 §V)
  optimizer: {name: adam}
trainer:
  max_epochs: 30
query:
  mode: pool
  budget: 1000
  subset_size: 200
  evaluation_size: 64
  batch_size: 128
  lookahead_steps: 1
hydra:
  sweeper:
    params:
      motivator: me,medo,mein,ee,hybrid,random
      seed: range(0,10)
