"""The coordination paper's reported numbers ("Results", Appendix Figures 2-11, Tables 2-5).

Source: ``/work/shared/seeds/001_67fc03d2b6ef9ab6.txt`` (CS 285 final project, Fall 2019,
"Coordination between Deep RL Agents for Virtual Football"). Every number below is quoted
from its text; the curves themselves do not survive, so these are the only values we
can put beside ours. All were measured with PPO2 (Stable Baselines) on Google Research
Football's minimap observation, one training run each.

Our mode names (:data:`hila.coordination.MODES`) for the paper's three setups:
``concurrent`` = "N agents trained concurrently", ``independent_with_bots`` = "N agents
trained independently alongside 'bots' ... then evaluated together", ``centralized`` =
"a single centralized agent that jointly controls the actions of the N players".
The paper describes ``parameter_sharing`` but did not run it.
"""

from __future__ import annotations

__all__ = ["PAPER", "PAPER_EVALS", "PAPER_MODES", "PAPER_THROUGHPUT", "PAPER_TRAINING_TIMESTEPS"]

#: The modes the paper ran (its conclusions compare these three).
PAPER_MODES = ("concurrent", "independent_with_bots", "centralized")

#: Training length of the paper's runs, per drill (Appendix figure captions).
PAPER_TRAINING_TIMESTEPS = {"academy_1_vs_1": 200_000, "academy_2_vs_1": 2_000_000,
                            "academy_3_vs_1": 250_000}

#: Training throughput of the paper's runs, timesteps per second (Appendix captions).
PAPER_THROUGHPUT = {
    "Fig. 2, 1v1 single agent": 303,
    "Fig. 3, 2v1 single agent, left player (with a bot)": 358,
    "Fig. 4, 2v1 single agent, right player (with a bot)": 379,
    "Fig. 5, 2v1 two agents simultaneously": 354,
    "Fig. 6, 2v1 (caption without title)": 383,
    "Fig. 7, 3v1 single agent, left player": 252,
    "Fig. 8, 3v1 single agent, right player": 265,
    "Fig. 9, 3v1 single agent, middle player": 245,
    "Fig. 10, 3v1 three agents simultaneously": 185,
    "Fig. 11, 3v1 single agent controlling 3 players": 245,
}

#: The 200-episode evaluations of separately trained agents (Tables 2-5): mean, std, max, min.
#: ``players`` are the attackers driven by trained agents; a bot plays the others.
PAPER_EVALS = {
    "table2": {"drill": "academy_2_vs_1", "players": "LM + RM", "mean": 0.655, "std": 0.486,
               "max": 1.0, "min": -1.0},
    "table3": {"drill": "academy_3_vs_1", "players": "LM + RM (bot CM)", "mean": 0.735,
               "std": 0.453, "max": 1.0, "min": -1.0},
    "table4": {"drill": "academy_3_vs_1", "players": "LM + CM (bot RM)", "mean": 0.79,
               "std": 0.407, "max": 1.0, "min": -1.0},
    "table5": {"drill": "academy_3_vs_1", "players": "LM + CM + RM", "mean": 0.75,
               "std": 0.433, "max": 1.0, "min": -1.0},
}

#: Learning-curve facts of "Results", per drill and mode. ``to_half``: timesteps at which
#: the average reward first reached 0.5; ``peak`` / ``peak_t``: the highest average reward
#: and when; ``final``: the range or level at the end of training; ``note``: the text.
PAPER = {
    "academy_1_vs_1": {
        "single": {"peak": 0.75, "peak_t": 100_000,
                   "note": "reaches its peak at around 100k timesteps of about 0.75; "
                           "not able to exceed that limit"},
    },
    "academy_2_vs_1": {
        "concurrent": {"to_half": 550_000, "peak": 0.65,
                       "note": "0.5 at 550k; peak of 0.65 and stabilizes there"},
        "independent_with_bots": {"to_half": 800_000, "final": (0.5, 0.7),
                                  "note": "0.5 at 800k; the individually trained players "
                                          "oscillate between 0.7 and 0.5"},
        "centralized": {"to_half": 1_500_000, "final": (0.4, 0.65),
                        "note": "0.5 at 1.5M; does not stabilize within 2M timesteps, "
                                "between 0.4 and 0.65 at the end"},
    },
    "academy_3_vs_1": {
        "concurrent": {"final": 0.8, "stable_from": 60_000,
                       "note": "each of the agents stabilized at 0.8 after only 60k timesteps"},
        "centralized": {"to_half": 70_000, "peak": 0.9, "peak_t": 210_000, "final": (0.6, 0.9),
                        "note": "0.5 after 70k; peak 0.9 after 210k; variable between 0.6 "
                                "and 0.9 at the end"},
        "independent_left": {"to_half": 25_000, "peak": 0.9, "peak_t": 200_000,
                             "note": "left player: 0.5 after 25k, peak 0.9 at 200k, not "
                                     "stable (down to 0.6)"},
        "independent_right": {"to_half": 60_000, "peak": 0.9, "peak_t": 180_000, "final": 0.7,
                              "note": "right player: 0.5 at 60k, peak 0.9 at 180k, 0.7 at "
                                      "the end"},
        "independent_middle": {"to_half": 25_000, "peak": 0.95, "peak_t": 155_000,
                               "final": (0.8, 0.9),
                               "note": "middle player: 0.5 at ~25k, peak 0.95 at 155k, "
                                       "0.8-0.9 at the end"},
    },
}
