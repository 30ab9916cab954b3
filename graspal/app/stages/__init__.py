"""graspal's own stages, registered in the entry-point group ``graspal.stages`` (pyproject.toml) as a third
party's are: collect → label → train → query → report."""
