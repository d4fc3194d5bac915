"""Q-network policies used by the algorithms in ``algos``."""

from algos.policies.recurrent_q import RecurrentQNetwork, RecurrentQPolicy

__all__ = ["RecurrentQNetwork", "RecurrentQPolicy"]
