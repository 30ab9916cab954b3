# graspal: collect → label → train → query → report, then any stage a plugin adds that is chosen.
# The main job: `graspal +backend=pybullet motivator=hybrid` (backend is chosen with `+`).
defaults:
  - graspal_schema
  - controller: grasp
  - network: conv3
  - motivator: random
  - trainer: default          # Lightning's groups, in lightning-hydra-template's manner
  - logger: csv               # logger=tensorboard, logger=[csv,tensorboard], ~logger
  - callbacks: default
  - _self_

# The main job's sizes: a demo that finishes in a few minutes on a 2-core laptop. The papers' sizes
# (512 trials, 250 epochs, |L| = 1000, …) come with +experiment=takahashi2018 or +experiment=wong2016.
# Chosen so that the whole job ends in about 5 minutes on a quiet 2-core machine: 225 training trials and
# 45 on each set of novel objects (validation, sealed test, near twins), one worker per core; Adam
# (Takahashi et al. 2018 §IV-B) at 3e-4, its epoch chosen on the validation objects; 25 live queries over
# |U_s| = 100 candidate goals and |U_e| = 32 (Takahashi et al. 2018's 200 and 64 make Hybrid's look-ahead
# four times as costly).
collect:
  trials: 360
  novel_fraction: 0.375     # 135 of 360 trials on novel objects, 45 per set
  workers: 0                # one per core, at most the backend's (the ROS bridge drives one robot)
train:
  patience: 4
  optimizer: {name: adam, lr: 3.0e-4}
trainer:
  max_epochs: 15
query:
  budget: 35                # |L|: the initial 10 and 25 queries
  subset_size: 100
  evaluation_size: 32

hydra:
  output_subdir: null        # graspal writes the job's record (.hydra/) once the run is accepted
  callbacks:
    graspal_sweep:           # one sweep at a time in a sweep directory
      _target_: graspal.app.sweep_lock.SweepLock
    graspal_job_dir:         # a refused run leaves its directory as it found it
      _target_: graspal.app.job_dirs.JobDirWatch
  job:
    name: graspal
    chdir: false
  run:                       # task_name names the output directory
    dir: outputs/${task_name}/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/${task_name}/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  help:
    app_name: graspal
    header: |
      graspal — a robot learns, from its own labelled trials, which grasps a scene affords.
      Stages: ${graspal_stages:} (choose with stages=[...]; they run in this order).
      Main job: graspal +backend=pybullet motivator=hybrid
      Subcommands (graspal <subcommand> --help for each):
      ${graspal_subcommands:}
    footer: |
      Choose a backend with +backend=<option>; sweep with -m (e.g. -m motivator=me,ee seed=0,1).
      Use --hydra-help for Hydra's own flags.
    template: |
      ${hydra.help.header}
      == Config groups (group=option; backend with +backend=option) ==
      $APP_CONFIG_GROUPS

      == Plugins (group=option) ==
      ${graspal_plugins:}

      == Options (override any key: collect.trials=100; plugin options: motivator=ee motivator.lookahead=head) ==
      ${graspal_options:}
      ${hydra.help.footer}
