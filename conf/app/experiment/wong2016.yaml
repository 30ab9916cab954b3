# @package _global_
# 001's experiment (Wong, Takahashi, Grupen): one fixed GRASP goal, 150 training trials and 75 on each set of
# novel objects (validation, sealed test, near twins), networks of 1, 3 and 5 conv layers (Fig. 9), then the
# novel-object table (Table I, K = 5 summed predictions per trial on its pre-grasp frames).
#   1. the dataset:  graspal +backend=pybullet +experiment=wong2016 stages=[collect,label]
#   2. the networks: graspal -m +experiment=wong2016 from_run=<the run of step 1>
#   3. the report:   graspal report outputs/graspal/multirun/<date>/<time>
# How many trials it takes: step 2 with train.trials=150,300,600,1200 on a larger collection
# (docs/results/wong2016/commands.sh).
# Training recipe: 001's RMSProp (α = 1e-5, 250 epochs on a quarter of the frames) learns no better here
# and costs ten times as long; Adam (000 §IV-B) at 3e-4 on every frame, stopped after 5 epochs without a
# better validation-object accuracy, converges in 10–20 epochs. 001's optimiser stays one override
# away: train.optimizer.name=rmsprop train.optimizer.lr=1e-5 trainer.max_epochs=250 train.subsample=0.25.
stages: [train]
backend:                   # 001 §II-B, §III: one fixed GRASP goal (a reflexive grasp); the scene alone decides γ
  head_tilt: [1.0, 1.0]    # 001 §II-D: the network sees the depth image alone, so the head keeps one angle
  settle_max_s: 2.0        # the snapshot waits until every object is still: the image shows the scene the trial meets
  goals:
    x_left: [0.34, 0.34]
    y_left: [0.30, 0.30]
    z_left: [0.15, 0.15]
  scenes:                  # objects anywhere in front of the robot, so a graspable one is straddled about half the time
    target_x: [0.15, 0.65]
    target_y: [-0.10, 0.10]
network:
  probes: {enabled: false} # 001's network: the depth image alone (one fixed goal leaves nothing to probe for)
controller:                # COMPRESS settles before it is judged: at ε1 = 0.15 /s it stopped at a force peak, and
  compress:                # grasps holding the target at 11–14 N were labelled QUIESCENT (docs/results/wong2016)
    eps1: 0.05
    eps2: 0.08             # both hands within ~28% of F_ref: pressing, not slipping
    max_duration_s: 3.0
collect:
  trials: 375
  novel_fraction: 0.6      # 225 of 375 trials on novel objects, 75 per set
  workers: 0               # one per core
label:
  train_frames: 100        # 001 keeps every 10 Hz frame of a trial (a trial here records about 18)
train:
  patience: 5
  optimizer: {name: adam, lr: 3.0e-4}
  predictions_per_trial: 5
trainer:
  max_epochs: 30
hydra:
  sweeper:
    params:
      network: conv1,conv3,conv5
