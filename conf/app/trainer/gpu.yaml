# The train stage on one GPU (refused in one line where none is present; the other stages follow
# fabric.accelerator).
defaults:
  - default
accelerator: gpu
