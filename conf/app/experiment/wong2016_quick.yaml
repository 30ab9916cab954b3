# @package _global_
# 001's comparison in miniature (the three networks, fewer trials and epochs):
#   graspal +backend=pybullet +experiment=wong2016_quick stages=[collect,label]
#   graspal -m +experiment=wong2016_quick from_run=<that run>
defaults:
  - wong2016
collect:
  trials: 150
label:
  train_frames: 40
trainer:
  max_epochs: 10
