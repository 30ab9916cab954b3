"""How learnable a run's labels are: label repeatability under replay and a privileged-input ceiling."""
