"""The query stage's library: 000 §IV-D's pool-based active learning, resumable query by query.

- ``config``: QueryConfig (plain data: the command line reads it without torch)
- ``loop``: run_episode, Episode (one episode between its queries), Learner, drive (any E episodes that query
  in step, to their budget), episode_streams
- ``lockstep``: run_lockstep, E episodes at once with their networks stacked (Lockstep)
- ``update``: the network's update after each query (TorchUpdate)
- ``initial``: the initial L; ``sources``: pool or live candidates; ``state``: what a resume needs
"""
