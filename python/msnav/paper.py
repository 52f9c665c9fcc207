"""The paper's numbers (docs/model.md, "The paper's results"), shown beside msnav's."""

import math

PATH_EFFICIENCY_TRIALS = 20  # trials per world and strategy
PATH_EFFICIENCY = {  # mean steps over PATH_EFFICIENCY_TRIALS trials; None: not given
    "env1_open": {"small": 1605.35, "medium": 480.0, "large": 547.45, "multiscale": 532.0},
    "env2_one_obstacle": {"small": 2326.95, "medium": None, "large": 2273.0, "multiscale": 686.0},
    "env3_two_obstacles": {"small": 838.90, "medium": 1522.90, "large": 1815.55,
                           "multiscale": 847.90},
    "env4_occluded_goal": {"small": 995.0, "medium": 2616.0, "large": 3752.35,
                           "multiscale": 780.0},
}
POLICY_WORLD = "env1_open"
POLICY_MEANS = {"small": 4301.0, "medium": 1788.0, "large": 1438.0, "multiscale": 738.0}
POLICY_SEMS = {"small": 412.0, "multiscale": 37.0}
POLICY_ANOVA = {"F": 127.36, "p": 1.22e-68, "df_between": 3, "df_within": 896}
TUKEY = {  # (group1, group2): (meandiff, p as printed)
    ("Large Scale", "Medium Scale"): (330.4, "0.322"),
    ("Large Scale", "Multiscale"): (-699.4, "0.0018"),
    ("Large Scale", "Small Scale"): (2879.9, "< 0.001"),
    ("Medium Scale", "Multiscale"): (-1029.8, "< 0.001"),
    ("Medium Scale", "Small Scale"): (2549.5, "< 0.001"),
    ("Multiscale", "Small Scale"): (3579.4, "< 0.001"),
}
COHEN_D = {("Multiscale", "Small Scale"): 0.94}
LABELS = {"small": "Small Scale", "medium": "Medium Scale", "large": "Large Scale",
          "multiscale": "Multiscale"}


def d_recomputed():
    """The paper's Multiscale vs Small Scale d from its own meandiff and SEMs (n = 225 each)."""
    n = 225
    s_small, s_multi = (POLICY_SEMS[k] * math.sqrt(n) for k in ("small", "multiscale"))
    s_pooled = math.sqrt(((n - 1) * s_small ** 2 + (n - 1) * s_multi ** 2) / (2 * n - 2))
    return TUKEY[("Multiscale", "Small Scale")][0] / s_pooled
