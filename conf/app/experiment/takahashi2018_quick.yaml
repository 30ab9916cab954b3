# @package _global_
# 000's protocol in miniature (all six motivators, six episodes each, |L| up to 60) for a 2-core laptop:
#   graspal +backend=pybullet +experiment=takahashi2018_quick stages=[collect,label,train]
#   graspal -m +experiment=takahashi2018_quick from_run=<that run>
#   graspal report outputs/graspal/multirun/<date>/<time> [--test paired]
# Six episodes because an exact test over fewer cannot find a difference: the smallest two-sided p of
# n vs n episodes is 2/C(2n, n) (3 vs 3: 0.1; 5 vs 5: 0.008; 6 vs 6: 0.002) and of the paired test over
# n shared seeds 2/2^n (5 pairs: 0.0625, never below 0.05; 6 pairs: 0.031). The report states it.
defaults:
  - takahashi2018
collect:
  trials: 120
trainer:
  max_epochs: 8
query:
  budget: 60
  subset_size: 100
  evaluation_size: 32
  steps: 5
hydra:
  sweeper:
    params:
      seed: range(0,6)
