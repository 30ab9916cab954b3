"""Grasp networks f_γ(z, g, s) (000 §III-A): the protocol in ``base``, 001's 1/3/5-conv nets in ``conv``,
E of them stacked as one module in ``stacked`` (episodes in lockstep)."""
