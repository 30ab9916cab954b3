"""How learnable a run's labels are: label repeatability under replay and a baseline on the simulator's geometry."""
