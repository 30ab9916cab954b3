# @package _global_
# 000's protocol (Takahashi et al., §IV-C/D): a recorded dataset of 512 trials (385 training, 127 on novel
# objects; 20 and 10 frames each), then six motivators × ten episodes, each from its own initial L,
# |U_s| = 200, N = 30, N_ε = 30, |U_e| = 64, B = 128, r_i = 0.03, M_G = 1, until |L| = 1000.
#   1. the dataset:  graspal +backend=pybullet +experiment=takahashi2018 stages=[collect,label,train]
#   2. the episodes: graspal -m +experiment=takahashi2018 from_run=<the run of step 1>
#   3. the report:   graspal report outputs/multirun/<date>/<time>
stages: [query]
backend:                  # the training targets as docs/results/takahashi2018 was made (the distractors are not among them)
  scenes:
    train_objects: [box, crate, jenga_tower, lego_brick, duck, teddy, mug, shape_sorter, blob_a, blob_b, ball, tray]
collect:
  trials: 512
  test_fraction: 0.248    # 127 of 512 trials on novel objects
label:
  train_frames: 20
  test_frames: 10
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
