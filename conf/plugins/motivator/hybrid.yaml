# Hybrid (H), 000 eq. (7): current entropy minus the expected future entropy.
_target_: graspal.motivators.expected_error.Hybrid
implementation: fast  # scorer of eq. (7): "fast" (all pairs batched) or "reference" (oracle)
lookahead: full  # layers eq. (6)'s step updates: "full" all (000); "head" those after the trunk (approximate)
