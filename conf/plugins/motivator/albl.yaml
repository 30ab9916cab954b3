# Active Learning by Learning (ALBL; Hsu & Lin 2015) over 000's motivators: a bandit draws one arm per query,
# rewarded by the accuracy the query gained per unit of query time + the arm's computation time (000's Q_t).
# Sweep the query time as a Q_t setting: graspal -m +experiment=takahashi2018_quick from_run=<run> motivator=albl
# motivator.query_time=1,30
_target_: graspal.motivators.albl.ActiveLearningByLearning
arms:  # name -> a motivator's plugin node (_target_ and its options); drop one with ~motivator.arms.<name>
  me:
    _target_: graspal.motivators.entropy.MaxEntropy
    implementation: fast
  medo:
    _target_: graspal.motivators.entropy.MCDropout
    passes: 30
    implementation: fast
  mein:
    _target_: graspal.motivators.entropy.InputNoise
    samples: 30
    radius: [0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.03]
    implementation: fast
  hybrid:
    _target_: graspal.motivators.expected_error.Hybrid
    implementation: fast
    lookahead: head
  random:
    _target_: graspal.motivators.random.Random
    implementation: fast
query_time: .inf  # t, seconds of a query in the Q_t to win (000: 1 or 30); inf: per query
p_min: 0.05  # the floor on every arm's probability (ALBL's p_min), at most 1/K for K arms
learning_rate: 2.0  # η of w_k ← w_k·exp(η·r/p_k) (bandit.py); 0: every arm at 1/K throughout
arm_cost: model  # c_k: "model" (FLOPs ÷ flops_per_second, reproducible) or "measured" (wall time)
flops_per_second: 1.0e+11  # the rate that turns an arm's FLOPs into seconds (arm_cost=model)
