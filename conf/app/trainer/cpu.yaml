# The train stage on the CPU, whatever the machine has (the other stages follow fabric.accelerator).
defaults:
  - default
accelerator: cpu
