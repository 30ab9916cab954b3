# Expected Error Reduction (EE), 000 eqs. (5)–(6): the least expected future entropy over U_e.
_target_: graspal.motivators.expected_error.ExpectedError
implementation: fast  # scorer of eqs. (5)–(6): "fast" (all pairs batched) or "reference" (oracle)
lookahead: full  # layers eq. (6)'s step updates: "full" all (000); "head" those after the trunk (approximate)
