"""The ground floor: both papers' vocabulary as plain data, imported by every floor above and importing none.

Trials, controller states and labels γ (``trial``), samples x = (z, g, s) (``samples``), the pool of candidates
(``pool``), bad input as one line (``errors``), how an option is declared (``options``, ``numbers``), the run's
artifacts with their writers and checked readers (``artifacts``, ``dataset_identity``), files replaced whole
(``atomic``), progress bars (``progress``), the command's signals (``signals``), the query's clock (``clock``)
and the machine it runs on (``machine``). No Hydra, no torch model.
"""
