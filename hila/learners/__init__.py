"""Classic tabular learners, one algorithm per file.

Each file has a pure update function on numpy arrays (the rule, with its
equation and source in the docstring) and a small class that holds the table,
the counters and the rng, with separate ``act`` and ``update`` calls.
"""

from hila.learners.automata import (
    LearningAutomaton,
    linear_reward_inaction_update,
    linear_reward_penalty_update,
)
from hila.learners.dyna_q import DynaQLearner, dyna_q_planning, expected_q_backup
from hila.learners.joint_action_q import (
    JointActionQLearner,
    joint_action_index,
    joint_action_q_update,
    joint_action_tuple,
)
from hila.learners.minimax_q import MinimaxQLearner, minimax_q_update, solve_matrix_game
from hila.learners.policy_gradient import (
    SoftmaxPolicyGradient,
    discounted_returns,
    reinforce_update,
)
from hila.learners.q_learning import QLearner, q_learning_update
from hila.learners.sarsa import SarsaLearner, sarsa_update
from hila.learners.transition_model import TransitionCounts, TransitionModel

__all__ = [
    "QLearner",
    "q_learning_update",
    "SarsaLearner",
    "sarsa_update",
    "DynaQLearner",
    "dyna_q_planning",
    "expected_q_backup",
    "TransitionModel",
    "TransitionCounts",
    "LearningAutomaton",
    "linear_reward_inaction_update",
    "linear_reward_penalty_update",
    "SoftmaxPolicyGradient",
    "reinforce_update",
    "discounted_returns",
    "MinimaxQLearner",
    "minimax_q_update",
    "solve_matrix_game",
    "JointActionQLearner",
    "joint_action_index",
    "joint_action_tuple",
    "joint_action_q_update",
]
