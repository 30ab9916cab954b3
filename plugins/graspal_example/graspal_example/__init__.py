"""An example third-party graspal plugin: the `margin` motivator, the `pooled_mlp` network and the `export` stage."""
