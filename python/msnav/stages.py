"""The fidelity study's stages: what each runs (protocol sizes, variants, root seeds,
maps and paths), which study it belongs to, and whether git tracks its files.
`scripts/fidelity` writes and runs a stage's experiment files from its entry here, and
the report (fidelity_report) reads the same table for its run table and for the files
a fresh checkout lacks; the script's docstring says what each stage is for.
"""

from typing import NamedTuple

SHORT = {"path_efficiency": "exp1", "policy_learning": "exp2"}
# Screening: the paper's protocols with fewer trials (Experiment 1) and fewer runs and
# episodes (Experiment 2; episodes 6..15 are scored). Mapping stays at 3 h + 3 h.
SCREEN = {"path_efficiency": {"trials": 2}, "policy_learning": {"runs": 2, "episodes": 16}}
FULL = {"path_efficiency": {"trials": 20}, "policy_learning": {"runs": 5, "episodes": 51}}
ENV4 = ["../worlds/env4_occluded_goal.yaml"]
MEDIUM_LARGE = {"name": "medium_large", "scales": ["medium", "large"]}
SMALL_MEDIUM = {"name": "small_medium", "scales": ["small", "medium"]}
# The mechanism runs: what each draws (maps at the episodes the figures show).
WHY = {"policy_learning": ({"strategies": ["large", "multiscale"], "runs": 1, "episodes": 51},
                           {"resolution": 0.5, "episodes": [5, 20, 50]}),
       "path_efficiency": ({"worlds": ["../worlds/env3_two_obstacles.yaml", "../worlds/env4_occluded_goal.yaml"],
                            "strategies": ["medium", "large", "multiscale"], "trials": 3},
                           {"resolution": 0.25})}
# The map runs: the paper's four worlds, one trial, the maps after goal discovery, of
# the finals' own mappings (write_stage).
MAPS = {"path_efficiency": ({"strategies": ["multiscale"], "trials": 1}, {"resolution": 0.25})}
# The rivals test: the finals' Experiment 1 in Env 4 only, with its maps, at root seeds
# beyond the study's (the maps stage holds seeds 1-3 beside the finals). Its prediction
# is written in docs/fidelity-why.md before the run.
RIVALS = {"path_efficiency": ({"worlds": ENV4, **FULL["path_efficiency"]}, {"resolution": 0.25})}
RIVAL_SEEDS = [4, 5, 6, 7, 8, 9]
# The pairs test: the rivals test left a lead (docs/fidelity-why.md): the small scale,
# not the large, may draw the default's multiscale agent away in Env 4. Fusing the
# other two scales without it tests that on the same mappings (the finals' name), and
# small + medium tests the large scale's part alike; for msnav's default and, as a
# second test written before it ran, authors_code. Its predictions are written in
# docs/fidelity-why.md before the runs.
PAIRS = {"path_efficiency": ({"worlds": ENV4, "trials": 10,
                              "strategies": [MEDIUM_LARGE, SMALL_MEDIUM]},
                             None)}
PAIR_SEEDS = list(range(1, 10))
# The leads runs: where authors_code's multiscale agent was slow in the pairs test
# (docs/fidelity.md, "The pairs test"), the paths of its first trials and of medium +
# large's, for the dominant scale of each step. No replacements: the first attempts.
LEADS = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["multiscale", MEDIUM_LARGE]}, None)}
LEAD_SEEDS = [1, 2, 4, 5, 6]
# The cooldown test: the leads runs' paths suggest that the as-coded cooldown cools the
# wrong scale in the three-scale fusion (docs/fidelity-why.md, "The cooldown's index").
# authors_code with a cooldown of the dominant scale itself (the own study's variant, so
# the own study's code and directory) on the pairs test's trials: the finals' mappings,
# multiscale and medium + large, first attempts. Its prediction is written before the run.
COOLDOWN_TEST = {"path_efficiency": ({"worlds": ENV4, "trials": 10, "strategies": ["multiscale", MEDIUM_LARGE]},
                                     None)}
# The top two: the ranking over both experiments at full size (docs/fidelity.md, "Which
# configuration holds the most claims") put authors_without_trace_floor above
# authors_code by the smallest margin it can show, at root seeds 1-3. The two at more
# seeds, on the same trials (the finals' name), settle which is the default; the rule
# that decides is written in docs/model-notes.md before the run.
TOP_TWO = ["authors_code", "authors_without_trace_floor"]
MORE_SEEDS = [4, 5]
# The ranking reads time-outs counted at the limit, the first attempts alone. In
# Experiment 1, authors_code's Env 4 multiscale agent times out in most of its trials at
# these seeds (the rivals stage), so ten replacements of each, for the successes view
# the ranking does not read, would multiply the stage's cost several times: Experiment
# 1 keeps first attempts only. (Experiment 2 ran with the finals' cap.)
TOP_TWO_CAP = {"path_efficiency": 0, "policy_learning": 10}
# The escape test: the default's large scale fails in Env 4 where it loops, and the
# default's short loop escape hands it back to the same loop (docs/fidelity-why.md,
# "a loop it cannot leave"). msnav's own cooldown of the looping scale (the own study's
# code) on the rivals stage's trials (the finals' name, seeds 4-9), the large scale
# alone, first attempts. Its prediction is written before the run.
ESCAPE_TEST = {"path_efficiency": ({"worlds": ENV4, "trials": 10, "strategies": ["large"]}, None)}
# The own-cooldown pairs test: with the looping scale cooled (either own variant), the
# multiscale agent in Env 4 is still slower than its best single scale at the finals'
# seeds (the own_final stage). Whether the large scale is what holds it back: the two
# two-scale fusions on the own_final stage's trials (the finals' name, seeds 1-3), first
# attempts. Its prediction is written in docs/fidelity-why.md before the run.
OWN_PAIRS = {"path_efficiency": ({"worlds": ENV4, "trials": 10, "strategies": [SMALL_MEDIUM, MEDIUM_LARGE]}, None)}
OWN_PAIR_SEEDS = [1, 2, 3]
# The first-turn test: in the why run's paths, authors_code's agents turn away from the
# goal at the first decision of each Experiment 2 episode, and an exploratory run put
# that on the carried-over place-cell layer (docs/fidelity-why.md). The profile with and
# without that choice, every strategy, one short run with paths, at seeds the
# exploration did not use, first attempts. Its prediction is written before the run.
FIRST_TURN = {"policy_learning": ({"runs": 1, "episodes": 11}, None)}
FIRST_TURN_VARIANTS = ["authors_code", "authors_without_episode_activity"]
FIRST_TURN_SEEDS = [3, 4, 5]
# Its follow-up: whether the turn comes from the adjacency learnt against the carried
# trace during the sensing steps. The profile with the adjacency frozen while it
# exploits (a diagnostic: the paper and the code both learn it), on the first-turn
# test's trials. Its prediction is written before the run.
FIRST_TURN_STDP = [{"name": "authors_without_exploit_adjacency", "profile": "authors_code",
                    "set": {"params.exploit_adjacency": False}}]
# The near-goal test: with the layer reset, where a lone scale's lock-out begins (an
# exploratory look at the first-turn file found it near the goal). The single scales at
# new seeds, with paths. Its prediction is written before the run.
NEAR_GOAL = {"policy_learning": ({"runs": 1, "episodes": 11, "strategies": ["small", "medium", "large"]}, None)}
NEAR_GOAL_SEEDS = [6, 7, 8]
# The reversals test: an exploratory look (an instrumented build, not kept) found the
# large scale's near-goal lock-out made by decisions that turn back and forth, not by
# circuits about the goal. The near-goal test's variant and scales at new seeds, with
# paths. Its prediction is written in docs/fidelity-why.md before the run.
REVERSAL_SEEDS = [9, 10, 11]
# The decisions behind the reversals: the reversals stage's trials (its name) again, with
# each decision's Q values and predictions kept, which needs code newer than the main
# study's, so a study of its own (results/fidelity/decisions/, pinned to its own commit).
# Its prediction is written in docs/fidelity-why.md before the run.
FINALISTS = 3  # besides default, authors_code and PRESET, the best of the screen
# Finalists chosen before any screen, besides default and authors_code: none.
PRESET = {"policy_learning": [], "path_efficiency": []}
# The key stage: full-size variants chosen from what the finals showed. Under
# authors_code the single-scale agents explore for almost all of every exploiting
# episode (the as-coded scale cooldown locks a lone scale out after its first loop), so
# the cooldown is taken out of the profile, and put into msnav's default.
# The Experiment 2 screen then showed two single choices under which msnav's default
# stops losing what it found and every scale's mean falls to near the paper's multiscale
# one at most seeds: TD once per decision, and the replay normalised by its largest
# change (docs/fidelity-screen.md), so their full-size runs join the key stage.
# msnav's own variants (the own stage): the scale cooldown without the as-coded lock-out
# of a lone scale (docs/experiments.md), from either base. The screen showed that the
# as-coded cooldown both ends multiscale's Env 4 loops and locks the
# single-scale agents into exploring; this one keeps the first and drops the second.
OWN = [{"name": "default_with_cooldown_every_decision", "set": {"params.scale_cooldown": "every_decision"}},
       {"name": "authors_with_cooldown_every_decision", "profile": "authors_code",
        "set": {"params.scale_cooldown": "every_decision"}}]
# The paper's replay: it describes the replay as playing back the path that led to the
# goal (MODEL.md sections 5 and 11); msnav's default and the authors' code spread it
# through the adjacency graph instead, so neither the profile nor the screen ever ran the
# paper's wording. From either base, at the screen's size on the screen's trials (its
# name), beside the screen's default and authors_code rows.
REPLAY = [{"name": "default_with_trajectory_replay", "set": {"params.replay": "trajectory"}},
          {"name": "authors_with_trajectory_replay", "profile": "authors_code",
           "set": {"params.replay": "trajectory"}}]
# The random-walk test: whether authors_code's single-scale Experiment 2 means are those of
# a walk that never uses its map (docs/fidelity-why.md, prediction written before the run).
# The profile with a validity threshold above the reward clamp (1e6), so no scale is ever
# valid; the single scales, under the finals' name. The walk learns nothing it uses, so one
# run per scale in Experiment 2; Experiment 1 (a reference, no prediction) 10 trials per
# scale, first attempts.
RANDOM_WALK = [{"name": "authors_never_exploiting", "profile": "authors_code",
                "set": {"params.validity_threshold": 1.0e9}}]
RANDOM_WALK_SIZES = {"path_efficiency": ({"trials": 10, "strategies": ["small", "medium", "large"]}, None),
                     "policy_learning": ({"runs": 1, "episodes": 51, "strategies": ["small", "medium", "large"]},
                                         None)}
# The loop-detector test: the authors' code counts loops from the robot's heading on every
# drive step and at every decision attempt, fallbacks included (params.loop_detector
# as_coded, docs/experiments.md), where msnav counts the change between valid decisions.
# The profile with and without it at the screen's size on the screen's trials (its name),
# by code newer than the main study's, so a study of its own (results/fidelity/loops/).
# Its prediction is written in docs/fidelity-why.md before the run. (The profile has set
# it since the full-size test; the loops study's pinned code predates that, so its
# authors_code rows are the profile without it, as the main study's are.)
LOOP_DETECTOR = [{"name": "authors_with_loop_detector_as_coded", "profile": "authors_code",
                  "set": {"params.loop_detector": "as_coded"}}]
LOOP_EXPLORING_ABOVE = 0.8  # the prediction: the single scales' pooled exploring share stays above this
# At full size: the variant alone under the finals' name (so on their mappings and trials,
# beside their authors_code rows), by the loops study's code. Its prediction adds that the
# Experiment 2 claims the finals' authors_code holds at every seed hold with it too.
LOOP_HELD_CLAIMS = ("lowest", "anova", "tukey")
# The history test: Experiment 1 as the commit that sets up its 20 saved trials on the last
# commit's layers (e97aea1, docs/experiments.md, "The code's history") runs it: the
# profile with that commit's differences. At full size under the finals' name (their
# trial seeds; the medium cells and the reward weights' start make new mappings), in a
# study of its own (results/fidelity/history/: trial_learning is newer than the main
# study's code). Its question is written in docs/fidelity-why.md before the run.
# Where that code fails in Env 4: the history stage's first Env 4 trials of the large and
# multiscale agents again, with their paths and the maps after goal discovery.
HISTORY_PATHS = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["large", "multiscale"]},
                                     {"resolution": 0.25})}
# Why it stays there: the large scale's first Env 4 trials again with each decision's Q
# values kept (`decisions: true`), for the history-decisions test.
HISTORY_DECISIONS = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["large"]}, None)}
# Whether it fails by its map or by its reading of it: the same trials with the maps after
# goal discovery as well, at root seeds 1-9, for the map-reading test.
HISTORY_MAP_READING = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["large"]},
                                           {"resolution": 0.25})}
MAP_READING_SEEDS = list(range(1, 10))
# The trap test: the same at root seeds new to the study.
TRAP_SEEDS = list(range(10, 16))
# The last commit's trap test: the profile as it stands (LOOP_DETECTOR's variant) in the
# same way, its multiscale agent's first three Env 4 trials, led mostly by the large scale.
HISTORY_LAST_COMMIT = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["multiscale"]},
                                           {"resolution": 0.25})}
HISTORY = [{"name": "authors_at_e97aea1", "profile": "authors_code",
            "set": {"params.scale_cooldown": "off", "params.exploit_speed": 8, "params.validity_threshold": 0.01,
                    "scales.medium.place_cells": 500, "params.goal_radius": 0.5, "params.reward_init_sigma": 0.01,
                    "params.trial_protocol": "count_timeouts", "params.trial_learning": "oja_and_adjacency"}}]
# The trial-learning test: e97aea1's variant with its trials' learning off (MODEL.md's frozen trials).
HISTORY_FROZEN = [{"name": "authors_at_e97aea1_frozen", "profile": "authors_code",
                   "set": {**HISTORY[0]["set"], "params.trial_learning": "frozen"}}]
# The escape test under e97aea1: the same with no loop ever counted to its limit.
HISTORY_NO_ESCAPES = [{"name": "authors_at_e97aea1_frozen_no_escapes", "profile": "authors_code",
                       "set": {**HISTORY_FROZEN[0]["set"], "params.loop_limit": 100000}}]
# The last commit's escape test: the last commit's profile with no loop ever counted to its limit.
LAST_COMMIT_NO_ESCAPES = [{"name": "authors_with_loop_detector_as_coded_no_escapes", "profile": "authors_code",
                           "set": {**LOOP_DETECTOR[0]["set"], "params.loop_limit": 100000}}]
# The mask test: the decision rule of the driver that first set up Experiment 1's saved trials
# (0db6241: a heading masked within 1.5 m, every scale fused with no validity threshold;
# docs/experiments.md) on e97aea1's variant, so on the history stage's mappings and trial
# seeds, in Env 4, every strategy. Its prediction is written in docs/fidelity-why.md before the run.
HISTORY_MASK = [{"name": "authors_at_e97aea1_mask_1_5", "profile": "authors_code",
                 "set": {**HISTORY[0]["set"], "params.d_safe": 1.5}},
                {"name": "authors_at_e97aea1_rule_of_0db6241", "profile": "authors_code",
                 "set": {**HISTORY[0]["set"], "params.d_safe": 1.5, "params.validity_threshold": 0.0}}]
HISTORY_MASK_SIZES = {"path_efficiency": ({"worlds": ENV4, **FULL["path_efficiency"]}, None)}
# The mapping-hours test: e97aea1's variant mapped for the 4 h + 4 h its controller set when
# Experiment 1's saved trials were set up (docs/fidelity-why.md), at the history stage's name,
# size and seeds, every world. Its prediction is written in docs/fidelity-why.md before the run.
HISTORY_MAPPED_4H = [{"name": "authors_at_e97aea1_mapped_4h", "profile": "authors_code",
                      "set": {**HISTORY[0]["set"], "mapping.oja_hours": 4.0, "mapping.adjacency_hours": 4.0}}]
# Its replication: both mappings at root seeds new to both (RIVAL_SEEDS), on the same trials.
HISTORY_MAPPINGS = HISTORY + HISTORY_MAPPED_4H
# The mapping-length probe: the same mapped for 6 h + 6 h, a diagnostic with no source
# (docs/fidelity-why.md), in Env 4, the large and multiscale agents, at the tests' seeds 1-9.
HISTORY_MAPPED_6H = [{"name": "authors_at_e97aea1_mapped_6h", "profile": "authors_code",
                      "set": {**HISTORY[0]["set"], "mapping.oja_hours": 6.0, "mapping.adjacency_hours": 6.0}}]
HISTORY_MAPPED_6H_SIZES = {"path_efficiency": ({"worlds": ENV4, "trials": 20, "strategies": ["large", "multiscale"]},
                                               None)}
# The last commit's mapping-length probe: the profile as it stands (LOOP_DETECTOR's variant)
# with MODEL.md's mapping and mapped for 6 h + 6 h, in Env 4, every strategy, first attempts.
def last_commit_mapped(hours, suffix=None, adjacency_hours=None):
    """The last commit's profile (LOOP_DETECTOR's variant) with `hours` of mapping phase A and
    `adjacency_hours` (the same unless given) of phase B, named by `suffix` (_mapped_<hours>h
    unless given; none for MODEL.md's 3 h + 3 h, which is LOOP_DETECTOR's own mapping)."""
    b = hours if adjacency_hours is None else adjacency_hours
    suffix = ("" if hours == b == 3 else f"_mapped_{hours:g}h") if suffix is None else suffix
    return {"name": LOOP_DETECTOR[0]["name"] + suffix, "profile": "authors_code",
            "set": {**LOOP_DETECTOR[0]["set"], "mapping.oja_hours": float(hours), "mapping.adjacency_hours": float(b)}}


LAST_COMMIT_MAPPINGS = LOOP_DETECTOR + [last_commit_mapped(6)]
LAST_COMMIT_PROBE_SEEDS = list(range(1, 7))
# The mapping-length curve: the same profile mapped for each of these hours per phase (every
# length but MODEL.md's 3 h a diagnostic with no source), at the probe's name and seeds, with
# each mapping's networks written (docs/fidelity-why.md). Its 3 h and 6 h variants are the
# probe's, so their rows come back bit for bit.
CURVE_HOURS = [1, 2, 3, 4, 6, 8, 12]
LAST_COMMIT_CURVE = [last_commit_mapped(h) for h in CURVE_HOURS]
# The flow tests' seed replication: the curve's 3 h and 12 h mappings (the flow tests' lengths)
# at six new root seeds, after the probe's (docs/fidelity-why.md).
CURVE_ENDS = [v for v in LAST_COMMIT_CURVE if v["set"]["mapping.oja_hours"] in (3.0, 12.0)]
CURVE_FLOW_MORE_SEEDS = list(range(7, 13))
# The escape-crossing test: the same mappings at six more root seeds, after the replication's,
# for its predictions, written after a reading of seeds 1-12 (docs/fidelity-why.md).
CURVE_FLOW_CROSSING_SEEDS = list(range(13, 19))
# The large-scale lead test in the trials: the curve's 3 h and 12 h mappings at every root seed
# the flow tests read, trial 0 of the multiscale agent and of the small-and-medium agent, the
# pairs test's fusion without the large scale (docs/fidelity-why.md).
LEAD_TRIAL_SEEDS = list(range(1, 19))
LEAD_TRIALS = {"path_efficiency": ({"worlds": ENV4, "trials": 1, "strategies": ["multiscale", SMALL_MEDIUM]}, None)}
# The lead across the worlds: the curve's 3 h and 12 h mappings in every world, the multiscale
# agent's 20 trials with their paths, for the scale that leads each step, at the root seeds of
# the 12 h mapping in every world (docs/fidelity-why.md).
WORLD_LEAD_SEEDS = [1, 2, 3]
WORLD_LEADS = {"path_efficiency": ({"strategies": ["multiscale"], **FULL["path_efficiency"]}, None)}
# The cell-count test: the curve's 3 h and 12 h mappings with the paper's table's 500 medium place
# cells in place of the code's 1000 (the authors_code profile's), the curve flows' trial 0, at the
# lead trials' root seeds (docs/fidelity-why.md).
MEDIUM_CELLS = [{**v, "name": v["name"] + "_medium_500_cells", "set": {**v["set"], "scales.medium.place_cells": 500}}
                for v in CURVE_ENDS]
# The norm trials: the curve's 3 h and 12 h mappings with the paper's replay norm (each replay step's
# activity over its largest rate) in place of the authors_code profile's L2, the multiscale agent's
# trial 0 with its path, at the lead trials' root seeds: a replay runs only once the goal is found, so
# the mappings are the curve's (docs/fidelity-why.md).
NORM_TRIALS = [{**v, "name": v["name"] + "_replay_norm_linf", "set": {**v["set"], "params.replay_norm": "linf"}}
               for v in CURVE_ENDS]
NORM_TRIAL_RUN = {"path_efficiency": ({"worlds": ENV4, "trials": 1, "strategies": ["multiscale"]}, None)}
# The norm in every world: the 3 h variant alone (MODEL.md's mapping), Experiment 1 at full size, first
# attempts, at the loops study's full-size root seeds, beside its rows of the same profile with the code's
# norm (docs/fidelity-why.md).
NORM_WORLD_SEEDS = [1, 2, 3]
# ... and at six more root seeds, the profile with the code's norm beside it by the same code.
NORM_WORLD_MORE_SEEDS = list(range(4, 10))
# The norm in Experiment 2 at more seeds: both norms by the same code at full size, after the first three seeds'.
NORM_POLICY_MORE_SEEDS = [4, 5, 6]
# ... and at two more, for the separation and the medium scale's map-led episodes at eight seeds.
NORM_POLICY_AGAIN_SEEDS = [7, 8]
# The claims with TD's prediction normalised in every world: TD runs in Experiment 2 alone, so in Experiment 1 both
# norms with it normalised are checked at one root seed against the raw rows, step for step; in Experiment 2 they
# run at the first three seeds (4-8 ran before), and all four at root seed 9, so that the study's ranking weighs
# them over the nine seeds Experiment 1 has (docs/fidelity-why.md).
NORM_WORLD_TD_CHECK_SEEDS = [4]
NORM_POLICY_NINTH_SEEDS = [9]
# The norm's decisions: the medium and large strategies alone at NORM_POLICY_MORE_SEEDS, both norms, with
# paths and every decision: whether the code's norm leaves the lone medium scale with no valid heading
# where the paper's lets it drive (docs/fidelity-why.md); and the same at NORM_POLICY_AGAIN_SEEDS, for the
# predictions its reading at the first three seeds gave.
def full_policy(strategies, maps=None):
    """Experiment 2 at FULL size with `strategies` alone and `maps` (None: none), as a Stage's sizes."""
    return {"policy_learning": ({**FULL["policy_learning"], "strategies": strategies}, maps)}


NORM_DECISIONS = full_policy(["medium", "large"])
# The norm's decisions without TD: the code's td_learning flag off (its default unless passed, driver.py:48;
# default_td_off's source) under both norms, the medium strategy alone with paths and decisions at
# NORM_POLICY_MORE_SEEDS: whether the norms' decisions differ through TD's working copy (docs/fidelity-why.md).
NORM_TD_OFF = [{**v, "name": v["name"] + "_td_off", "set": {**v["set"], "params.td_rate": 0}}
               for v in LOOP_DETECTOR + NORM_TRIALS[:1]]
NORM_DECISIONS_MEDIUM = full_policy(["medium"])
# ... and with TD's prediction normalised, a(v) (the screen's sourced authors_td_normalized) in place of the
# profile's raw w . v, under both norms, the same trials: whether the lowering the raw prediction makes at the
# agent's own cells is what frees the lone medium scale under the paper's norm (docs/fidelity-why.md).
NORM_TD_NORMALIZED = [{**v, "name": v["name"] + "_td_normed",
                       "set": {**v["set"], "params.td_prediction": "normalized"}}
                      for v in LOOP_DETECTOR + NORM_TRIALS[:1]]
# The TD-rate probe (no source, not a variant for the claims): the code's norm at four times TD's rate and the
# paper's at a quarter, the same trials: whether the lowering's size against the map's slope decides
# (docs/fidelity-why.md).
NORM_TD_RATES = [{**LOOP_DETECTOR[0], "name": LOOP_DETECTOR[0]["name"] + "_td_x4",
                  "set": {**LOOP_DETECTOR[0]["set"], "params.td_rate": 0.4}},
                 {**NORM_TRIALS[0], "name": NORM_TRIALS[0]["name"] + "_td_x0_25",
                  "set": {**NORM_TRIALS[0]["set"], "params.td_rate": 0.025}}]
# The norm's maps: the medium strategy alone on the same trials at NORM_POLICY_MORE_SEEDS, both norms, with the maps
# after the episodes before three of the decisions' scored episodes, so each map can be set beside the decisions
# the next episode starts from (docs/fidelity-why.md); and the same at NORM_POLICY_AGAIN_SEEDS.
NORM_MAP_EPISODES = [5, 25, 45]
NORM_MAPS = full_policy(["medium"], {"resolution": 0.5, "episodes": NORM_MAP_EPISODES})
# The last commit's 12 h mapping in every world: the curve's longest mapping, every world and
# strategy, first attempts, at --seeds (docs/fidelity-why.md).
LAST_COMMIT_12H = [last_commit_mapped(12)]
# The adjacency-strength test: the curve's 3 h mapping with the adjacency learned at twice the
# rate, and its 6 h mapping at half the rate. Exploring does not read the adjacency and its
# rule does not read its own weights, so each is that mapping's adjacency scaled by the factor,
# with its place fields and walk unchanged: a longer mapping's adjacency size without its
# fields, and its fields without that size (docs/fidelity-why.md).
ADJACENCY_STRENGTH = [
    {"name": LOOP_DETECTOR[0]["name"] + "_adjacency_2x", "profile": "authors_code",
     "set": {**LOOP_DETECTOR[0]["set"], "params.r_pp": 2.0}},
    {"name": LOOP_DETECTOR[0]["name"] + "_mapped_6h_adjacency_half", "profile": "authors_code",
     "set": {**LAST_COMMIT_MAPPINGS[1]["set"], "params.r_pp": 0.5}}]
# The phase test: which phase's length the longer mapping acts through, phase A's (Oja: the
# place fields) or phase B's (the adjacency, learned on those fields): 6 h of one and MODEL.md's
# 3 h of the other (docs/fidelity-why.md).
PHASE_LENGTHS = [last_commit_mapped(6, "_oja_6h", adjacency_hours=3),
                 last_commit_mapped(3, "_adjacency_6h", adjacency_hours=6)]
# The overlap-cut test: the curve's 3 h mapping with the adjacency rule seeing, on each step,
# only the place-cell rates of at least a share of the scale's largest (params.stdp_rate_share,
# a diagnostic of msnav's own, no source): exploring reads no adjacency and Oja's rule no share,
# so the same place fields and walk, with the adjacency learned on a narrower overlap. The
# shares are a dose series from the field tests' half-maximum up (docs/fidelity-why.md). The
# uncut 3 h mapping runs first, a control of the code that runs the test: it must give the
# probe's first attempts, the curve's networks and the curve flows' trial 0 and maps again.
OVERLAP_CUT_SHARES = [0.5, 0.75, 0.9]
OVERLAP_CUT = LAST_COMMIT_MAPPINGS[:1] + [
    {"name": LOOP_DETECTOR[0]["name"] + f"_stdp_share_{round(100 * share)}", "profile": "authors_code",
     "set": {**LOOP_DETECTOR[0]["set"], "params.stdp_rate_share": share}} for share in OVERLAP_CUT_SHARES]
# The size-matched cut: the strongest cut with each scale's adjacency rate raised by the median
# over the seeds of its uncut adjacency norm over the cut one's (the overlap-cut test's
# networks, rounded to 0.01), so that the cut orders the adjacency without shrinking it. The
# rule is linear in r_pp and nothing it reads depends on the adjacency, so each scale's
# adjacency is the cut one times its factor (docs/fidelity-why.md).
OVERLAP_SIZE_FACTORS = {"small": 4.17, "medium": 5.01, "large": 1.96}
OVERLAP_CUT_SIZED = [{"name": OVERLAP_CUT[-1]["name"] + "_size_matched", "profile": "authors_code",
                      "set": {**OVERLAP_CUT[-1]["set"],
                              **{f"scales.{k}.params.r_pp": f for k, f in OVERLAP_SIZE_FACTORS.items()}}}]
# The curve's static-flow test: the curve's mappings again (its networks, bit for bit), the
# multiscale agent's trial 0 alone (the curve's first attempt) with its path, decisions and
# the maps after goal discovery, for static flows from each length's stored networks.
CURVE_FLOWS = {"path_efficiency": ({"worlds": ENV4, "trials": 1, "strategies": ["multiscale"]},
                                   {"resolution": 0.25})}
HISTORY_TRIALS = {"path_efficiency": ({"worlds": ENV4, "trials": 3, "strategies": ["large"]}, None)}
# The wall-end replication: the same with 20 trials, its trials 3-19 new; and the same
# trials again with their paths and decisions (the escape-rate test).
HISTORY_MORE_TRIALS = {"path_efficiency": ({"worlds": ENV4, "trials": 20, "strategies": ["large"]}, None)}
COOLDOWN_KEY = ["authors_without_scale_cooldown", "default_with_scale_cooldown"]
KEY = {"path_efficiency": COOLDOWN_KEY,
       "policy_learning": COOLDOWN_KEY + ["default_with_td_schedule", "default_with_replay_norm"]}


class Stage(NamedTuple):
    """A stage of the study: everything that sets its experiment file and its files.
    sizes: {kind: (overrides of the paper's experiment, maps or None)}, the kinds it runs;
    cap: how often a timed-out trial is replaced at most (replace_timeouts variants), or
         {kind: that} where the kinds differ;
    variants: which variants, by name of the rule in stage_variants;
    seeds: its root seeds (None: --seeds; FIRST_SEED: the first of them);
    name: the stage whose experiment name it takes, and so whose mapping and trial seeds
    (they derive from the root seed, the experiment's name and the world's; None: its own);
    paths: it keeps each trial's path; tracked: git tracks its files (none with paths);
    study: the directory and pin of the study it belongs to (None: results/fidelity/);
    label: what the report's run table says of its size; decisions: it keeps each
    trial's decisions too (with its path); networks: it also writes its mappings' networks
    (`msnav map`, into {exp1,exp2}_<stage>_networks.h5 beside its result file); networks_from:
    the stage of its study whose networks its run reads instead of mapping again (the same
    mappings: the same name, variants' mapping parts and seeds)."""
    sizes: dict
    cap: object
    variants: str
    seeds: object = None
    name: str = None
    paths: bool = False
    tracked: bool = True
    study: str = None
    label: str = "full"
    decisions: bool = False
    networks: bool = False
    networks_from: str = None


FIRST_SEED = "first"


def probe_stage(variants, label, networks=False):
    """The last commit's mapping-length probe's shape, and that of the stages set beside it:
    the finals' name, LAST_COMMIT_PROBE_SEEDS, Env 4, 20 first attempts, in the history
    study, tracked."""
    return Stage({"path_efficiency": ({"worlds": ENV4, "trials": 20}, None)}, 0, variants,
                 seeds=LAST_COMMIT_PROBE_SEEDS, name="final", study="history", label=label, networks=networks)


def overlap_stages(name, what, test):
    """The overlap study's pair of stages for the variants `name` names (stage_variants):
    `name`, Env 4 with 20 first attempts and its networks (tracked, but for the networks), and
    `name`_maps, the multiscale agent's trial 0 of the same mappings with the maps after goal
    discovery, read from its networks (untracked), at LAST_COMMIT_PROBE_SEEDS and the finals'
    name. what, test: the run table's words for its variants and its test."""
    first = Stage({"path_efficiency": ({"worlds": ENV4, "trials": 20}, None)}, 0, name, seeds=LAST_COMMIT_PROBE_SEEDS,
                  name="final", study="overlap", networks=True,
                  label=f"full mapping, Env 4, {what}, first attempts, with networks ({test}, no source)")
    maps = first._replace(sizes=CURVE_FLOWS, networks=False, networks_from=name, paths=True, tracked=False,
                          label=f"full mapping, Env 4, {test}'s mappings, the multiscale agent's trial 0 with the "
                                "maps after goal discovery (its maps, no source)")
    return {name: first, f"{name}_maps": maps}


def norm_stage(kind, size, cap, variants, seeds, name, label):
    """A stage of the replay norm's tests in every world and in Experiment 2: `kind` alone at `size` (FULL or
    SCREEN) with `cap` replacements, under `name`'s name, in the history study, tracked."""
    return Stage({kind: (size[kind], None)}, cap, variants, seeds=seeds, name=name, study="history", label=label)


def decisions_stage(sizes, variants, seeds, label):
    """A stage of the norm's decisions: `sizes` with up to 10 replacements, `variants` at `seeds`, under the finals'
    name, in the history study, with paths and every decision, untracked."""
    return Stage(sizes, 10, variants, seeds=seeds, name="final", study="history", paths=True, tracked=False,
                 decisions=True, label=label)


def curve_ends_stage(seeds, which, test):
    """The curve's 3 h and 12 h mappings (CURVE_ENDS) again at root seeds `seeds`, run as the
    curve flows' stage runs them: the multiscale agent's trial 0 with decisions, maps and
    networks. which, test: the run table's words for its seeds and its test."""
    return Stage(CURVE_FLOWS, 0, "last_commit_curve_ends", seeds=seeds, name="final", study="history", paths=True,
                 tracked=False, decisions=True, networks=True,
                 label="full mapping of 3 and 12 h per phase, Env 4, the last commit's multiscale agent's trial 0 "
                       f"with decisions, maps and networks, at {which} root seeds ({test}, no source but 3 h)")


BOTH = lambda sizes: {kind: (sizes[kind], None) for kind in SHORT}  # noqa: E731
# In the order --stage all runs them, and the report's run table lists them. The screen,
# replay and own stages, at reduced size, replace a timed-out trial 3 times at most; the
# full-size ones 10 times; the runs that keep first attempts only (maps, leads, cooldown),
# never. The replay and own stages take the screen's name, so the own stage's default and
# authors_code rows are the screen's trials again (the same numbers, or the newer code
# changed them); the Env 4 stages take the finals' name, so they rerun the finals'
# mappings and trials.
STAGES = {
    "screen": Stage(BOTH(SCREEN), 3, "every", label="reduced"),
    "final": Stage(BOTH(FULL), 10, "final"),
    "key": Stage(BOTH(FULL), 10, "key"),
    "screened": Stage(BOTH(FULL), 10, "screened"),
    "top_two": Stage(BOTH(FULL), TOP_TWO_CAP, "top_two", seeds=MORE_SEEDS, name="final",
                     label="full, the top two at more seeds"),
    "why": Stage(WHY, 10, "default_and_authors", seeds=FIRST_SEED, paths=True, tracked=False,
                 label="small, with maps (mechanisms)"),
    "maps": Stage(MAPS, 0, "default_and_authors", name="final", paths=True, tracked=False,
                  label="mapping in full, one trial (maps)"),
    "rivals": Stage(RIVALS, 10, "default_and_authors", seeds=RIVAL_SEEDS, name="final", tracked=False,
                    label="full, Env 4 alone, with maps (the rival test)"),
    "pairs": Stage(PAIRS, 10, "default_and_authors", seeds=PAIR_SEEDS, name="final",
                   label="full mapping, Env 4, two-scale fusions (the pairs test)"),
    "leads": Stage(LEADS, 0, "authors", seeds=LEAD_SEEDS, name="final", paths=True, tracked=False,
                   label="full mapping, Env 4, with paths (who leads)"),
    "first_turn": Stage(FIRST_TURN, 0, "first_turn", seeds=FIRST_TURN_SEEDS, paths=True, tracked=False,
                        label="short, with paths (the first-turn test)"),
    "first_turn_stdp": Stage(FIRST_TURN, 0, "first_turn_stdp", seeds=FIRST_TURN_SEEDS, name="first_turn",
                             paths=True, tracked=False,
                             label="short, with paths (the first-turn test, adjacency frozen)"),
    "near_goal": Stage(NEAR_GOAL, 0, "near_goal", seeds=NEAR_GOAL_SEEDS, paths=True, tracked=False,
                       label="short, with paths (where a lone scale is locked out)"),
    "reversals": Stage(NEAR_GOAL, 0, "near_goal", seeds=REVERSAL_SEEDS, paths=True, tracked=False,
                       label="short, with paths (how a lone scale trips the loop detector)"),
    "reversal_decisions": Stage(NEAR_GOAL, 0, "near_goal", seeds=REVERSAL_SEEDS, name="reversals", paths=True,
                                tracked=False, study="decisions", decisions=True,
                                label="short, with paths and decisions (the reversals test's decisions)"),
    "replay": Stage(BOTH(SCREEN), 3, "replay", name="screen", label="reduced, the paper's trajectory replay"),
    "replay_final": Stage(BOTH(FULL), 10, "replay", name="final",
                          label="full, the paper's trajectory replay on the finals' trial seeds"),
    "own": Stage(BOTH(SCREEN), 3, "own", name="screen", study="own", label="reduced, msnav's own variants"),
    "own_final": Stage(BOTH(FULL), 10, "own_only", name="final", study="own", label="full, msnav's own variants"),
    "cooldown": Stage(COOLDOWN_TEST, 0, "cooldown", seeds=PAIR_SEEDS, name="final", study="own",
                      label="full mapping, Env 4 (the cooldown test)"),
    "escape": Stage(ESCAPE_TEST, 0, "escape", seeds=RIVAL_SEEDS, name="final", study="own",
                    label="full mapping, Env 4, the large scale (the escape test)"),
    "own_pairs": Stage(OWN_PAIRS, 0, "own_only", seeds=OWN_PAIR_SEEDS, name="final", study="own",
                       label="full mapping, Env 4, two-scale fusions (the own-cooldown pairs test)"),
    "random_walk": Stage(RANDOM_WALK_SIZES, {"path_efficiency": 0, "policy_learning": 10}, "random_walk",
                         name="final", label="the single scales never exploiting (the random-walk test)"),
    "loop_detector": Stage(BOTH(SCREEN), 3, "loop_detector", name="screen", study="loops",
                           label="reduced, the authors' loop detector (the loop-detector test)"),
    "history": Stage({"path_efficiency": (FULL["path_efficiency"], None)}, 10, "history", name="final",
                     study="history", label="full, Experiment 1 as the code of e97aea1 ran it (the history test)"),
    "history_paths": Stage(HISTORY_PATHS, 0, "history", name="final", study="history", paths=True, tracked=False,
                           label="full mapping, Env 4, with paths and maps (where e97aea1's code fails)"),
    "history_decisions": Stage(HISTORY_DECISIONS, 0, "history", name="final", study="history", paths=True,
                               tracked=False, decisions=True,
                               label="full mapping, Env 4, the large scale with paths and decisions "
                                     "(the history-decisions test)"),
    "history_decisions_more": Stage(HISTORY_DECISIONS, 0, "history", seeds=RIVAL_SEEDS, name="final", study="history",
                                    paths=True, tracked=False, decisions=True,
                                    label="full mapping, Env 4, the large scale with decisions at more seeds "
                                          "(the heading test)"),
    "history_map_reading": Stage(HISTORY_MAP_READING, 0, "history", seeds=MAP_READING_SEEDS, name="final",
                                 study="history", paths=True, tracked=False, decisions=True, networks=True,
                                 label="full mapping, Env 4, the large scale with decisions, maps and networks "
                                       "(the map-reading and stored-preplay tests)"),
    "history_map_reading_more": Stage(HISTORY_MAP_READING, 0, "history", seeds=TRAP_SEEDS, name="final",
                                      study="history", paths=True, tracked=False, decisions=True, networks=True,
                                      label="full mapping, Env 4, the large scale with decisions, maps and "
                                            "networks at more seeds (the trap test)"),
    "history_last_commit": Stage(HISTORY_LAST_COMMIT, 0, "loop_detector_only", seeds=MAP_READING_SEEDS, name="final",
                                 study="history", paths=True, tracked=False, decisions=True, networks=True,
                                 label="full mapping, Env 4, the last commit's multiscale agent with decisions, maps "
                                       "and networks (the last commit's trap test)"),
    "history_frozen": Stage(HISTORY_TRIALS, 0, "history_frozen", seeds=MAP_READING_SEEDS + TRAP_SEEDS, name="final",
                            study="history", label="full mapping, Env 4, the large scale of e97aea1 with its trials "
                                                   "frozen (the trial-learning test)"),
    "history_frozen_more": Stage(HISTORY_MORE_TRIALS, 0, "history_frozen", seeds=MAP_READING_SEEDS + TRAP_SEEDS,
                                 name="final", study="history",
                                 label="full mapping, Env 4, the large scale of e97aea1 with its trials frozen, 20 "
                                       "trials a mapping (the wall-end replication)"),
    "history_frozen_paths": Stage(HISTORY_MORE_TRIALS, 0, "history_frozen", seeds=MAP_READING_SEEDS + TRAP_SEEDS,
                                  name="final", study="history", paths=True, tracked=False, decisions=True,
                                  label="full mapping, Env 4, the wall-end replication's trials with paths and "
                                        "decisions (the escape-rate test)"),
    "history_no_escapes": Stage(HISTORY_TRIALS, 0, "history_no_escapes", seeds=MAP_READING_SEEDS + TRAP_SEEDS,
                                name="final", study="history",
                                label="full mapping, Env 4, the large scale of e97aea1 frozen and without loop "
                                      "escapes (the escape test under e97aea1)"),
    "history_last_commit_no_escapes": Stage({"path_efficiency": (HISTORY_LAST_COMMIT["path_efficiency"][0], None)}, 0,
                                            "last_commit_no_escapes", seeds=MAP_READING_SEEDS, name="final",
                                            study="history",
                                            label="full mapping, Env 4, the last commit's multiscale agent without "
                                                  "loop escapes or cooldowns (the last commit's escape test)"),
    "history_mask": Stage(HISTORY_MASK_SIZES, 10, "history_mask", name="final", study="history",
                          label="full, Env 4, e97aea1's variant with 0db6241's 1.5 m mask, and with no validity "
                                "threshold too (the mask test)"),
    "history_mapped_4h": Stage({"path_efficiency": (FULL["path_efficiency"], None)}, 10, "history_mapped_4h",
                               name="final", study="history",
                               label="full, Experiment 1 as e97aea1 ran it, mapped for 4 h + 4 h (the mapping-hours "
                                     "test)"),
    "history_mapped_4h_more": Stage({"path_efficiency": (FULL["path_efficiency"], None)}, 10, "history_mappings",
                                    seeds=RIVAL_SEEDS, name="final", study="history",
                                    label="full, Experiment 1 as e97aea1 ran it, mapped for 3 h + 3 h and for 4 h "
                                          "+ 4 h, at more seeds (the mapping-hours replication)"),
    "history_mapped_6h": Stage(HISTORY_MAPPED_6H_SIZES, 10, "history_mapped_6h", seeds=MAP_READING_SEEDS,
                               name="final", study="history",
                               label="full mapping of 6 h + 6 h, Env 4, e97aea1's large and multiscale agents (the "
                                     "mapping-length probe, no source)"),
    "history_last_commit_6h": probe_stage("last_commit_mappings",
                                          label="full mapping of 3 h + 3 h and 6 h + 6 h, Env 4, the last commit's "
                                                "profile, first attempts (the last commit's mapping-length probe, "
                                                "no source)"),
    "history_last_commit_6h_worlds": Stage({"path_efficiency": (FULL["path_efficiency"], None)}, 0,
                                           "last_commit_6h", name="final", study="history",
                                           label="full size, mapping of 6 h + 6 h, the last commit's profile, first "
                                                 "attempts (its mapping-length probe in every world, no source)"),
    "history_last_commit_12h_worlds": Stage({"path_efficiency": (FULL["path_efficiency"], None)}, 0,
                                            "last_commit_12h", name="final", study="history",
                                            label="full size, mapping of 12 h + 12 h, the last commit's profile, "
                                                  "first attempts (its 12 h mapping in every world, no source)"),
    "history_mapping_curve": probe_stage("last_commit_curve", networks=True,
                                         label="full mapping of 1 to 12 h per phase, Env 4, the last commit's "
                                               "profile, first attempts, with networks (the mapping-length curve, "
                                               "no source but 3 h)"),
    "history_adjacency_strength": probe_stage("adjacency_strength", networks=True,
                                              label="full mapping, Env 4, the last commit's profile mapped 3 h with "
                                                    "twice the adjacency rate and 6 h with half, first attempts, "
                                                    "with networks (the adjacency-strength test, no source)"),
    "history_phase_lengths": probe_stage("phase_lengths",
                                         label="full mapping, Env 4, the last commit's profile with 6 h of one "
                                               "mapping phase and 3 h of the other, first attempts (the phase "
                                               "test, no source)"),
    "history_curve_flows": Stage(CURVE_FLOWS, 0, "last_commit_curve", seeds=LAST_COMMIT_PROBE_SEEDS, name="final",
                                 study="history", paths=True, tracked=False, decisions=True, networks=True,
                                 label="full mapping of 1 to 12 h per phase, Env 4, the last commit's multiscale "
                                       "agent's trial 0 with decisions, maps and networks (the curve's static-flow "
                                       "test, no source but 3 h)"),
    "history_curve_flows_more": curve_ends_stage(CURVE_FLOW_MORE_SEEDS, "new", "the flow tests' seed replication"),
    "history_curve_flows_crossings": curve_ends_stage(CURVE_FLOW_CROSSING_SEEDS, "more", "the escape-crossing test"),
    "history_lead_trials": Stage(LEAD_TRIALS, 0, "last_commit_curve_ends", seeds=LEAD_TRIAL_SEEDS, name="final",
                                 study="history", paths=True, tracked=False, decisions=True,
                                 label="full mapping of 3 and 12 h per phase, Env 4, the last commit's multiscale "
                                       "and small-and-medium agents' trial 0 with decisions, at root seeds 1-18 (the "
                                       "large-scale lead test in the trials, no source but 3 h)"),
    "history_world_leads": Stage(WORLD_LEADS, 0, "last_commit_curve_ends", seeds=WORLD_LEAD_SEEDS, name="final",
                                 study="history", paths=True, tracked=False,
                                 label="full size, mapping of 3 and 12 h per phase, every world, the last commit's "
                                       "multiscale agent with paths, first attempts, at root seeds 1-3 (the lead "
                                       "across the worlds, no source but 3 h)"),
    "history_medium_cells": Stage(CURVE_FLOWS, 0, "medium_cells", seeds=LEAD_TRIAL_SEEDS, name="final", study="history",
                                  paths=True, tracked=False, decisions=True, networks=True,
                                  label="full mapping of 3 and 12 h per phase, Env 4, the last commit's profile with "
                                        "the paper's 500 medium place cells, the multiscale agent's trial 0 with "
                                        "decisions, maps and networks, at root seeds 1-18 (the cell-count test)"),
    "history_norm_trials": Stage(NORM_TRIAL_RUN, 0, "norm_trials", seeds=LEAD_TRIAL_SEEDS, name="final",
                                 study="history", paths=True, tracked=False,
                                 label="full mapping of 3 and 12 h per phase, Env 4, the last commit's profile with "
                                       "the paper's replay norm, the multiscale agent's trial 0, at root seeds 1-18 "
                                       "(the norm trials)"),
    "history_norm_worlds": norm_stage("path_efficiency", FULL, 0, "norm_3h", NORM_WORLD_SEEDS, "final",
                                      "full size, MODEL.md's mapping, the last commit's profile with the paper's "
                                      "replay norm, first attempts (the norm in every world)"),
    "history_norm_worlds_more": norm_stage("path_efficiency", FULL, 0, "norm_3h_both", NORM_WORLD_MORE_SEEDS, "final",
                                           "full size, MODEL.md's mapping, the last commit's profile with the code's "
                                           "and with the paper's replay norm, first attempts (the norm in every "
                                           "world at more seeds)"),
    "history_norm_screen": norm_stage("policy_learning", SCREEN, 3, "norm_3h_both", NORM_WORLD_SEEDS, "screen",
                                      "reduced, the last commit's profile with the code's and with the paper's replay "
                                      "norm (the norm in Experiment 2 at the screen's size)"),
    "history_norm_policy": norm_stage("policy_learning", FULL, 10, "norm_3h", NORM_WORLD_SEEDS, "final",
                                      "full, the last commit's profile with the paper's replay norm on the finals' "
                                      "trials (the norm in Experiment 2 at full size)"),
    "history_norm_policy_more": norm_stage("policy_learning", FULL, 10, "norm_3h_both", NORM_POLICY_MORE_SEEDS,
                                           "final", "full, the last commit's profile with the code's and with the "
                                           "paper's replay norm on the finals' trials (the norm in Experiment 2 at "
                                           "more seeds)"),
    "history_norm_policy_again": norm_stage("policy_learning", FULL, 10, "norm_3h_both", NORM_POLICY_AGAIN_SEEDS,
                                            "final", "full, the last commit's profile with the code's and with the "
                                            "paper's replay norm on the finals' trials (the norm in Experiment 2 at "
                                            "two more seeds)"),
    "history_norm_policy_td_normalized": norm_stage("policy_learning", FULL, 10, "norm_td_normalized",
                                                    NORM_POLICY_MORE_SEEDS, "final",
                                                    "full, the last commit's profile with the code's and with the "
                                                    "paper's replay norm, TD's prediction normalised, on the finals' "
                                                    "trials (the claims with TD's prediction normalised)"),
    "history_norm_policy_td_normalized_again": norm_stage("policy_learning", FULL, 10, "norm_td_normalized",
                                                          NORM_POLICY_AGAIN_SEEDS, "final",
                                                          "full, the claims with TD's prediction normalised at two "
                                                          "more seeds"),
    "history_norm_worlds_td_normalized": norm_stage("path_efficiency", FULL, 0, "norm_td_normalized",
                                                    NORM_WORLD_TD_CHECK_SEEDS, "final",
                                                    "full size, MODEL.md's mapping, the last commit's profile with the "
                                                    "code's and with the paper's replay norm, TD's prediction "
                                                    "normalised, first attempts (the Experiment 1 check of TD's "
                                                    "prediction)"),
    "history_norm_policy_td_normalized_first": norm_stage("policy_learning", FULL, 10, "norm_td_normalized",
                                                          NORM_WORLD_SEEDS, "final",
                                                          "full, the claims with TD's prediction normalised at the "
                                                          "first three seeds"),
    "history_norm_policy_td_normalized_ninth": norm_stage("policy_learning", FULL, 10, "norm_td_four",
                                                          NORM_POLICY_NINTH_SEEDS, "final",
                                                          "full, both norms with the raw and with the normalised TD "
                                                          "prediction on the finals' trials (the four at a ninth "
                                                          "seed)"),
    "history_norm_decisions": decisions_stage(NORM_DECISIONS, "norm_3h_both", NORM_POLICY_MORE_SEEDS,
                                              "full, the medium and large strategies, the last commit's profile with "
                                              "the code's and with the paper's replay norm on the finals' trials, "
                                              "with paths and decisions (the norm's decisions)"),
    "history_norm_decisions_again": decisions_stage(NORM_DECISIONS, "norm_3h_both", NORM_POLICY_AGAIN_SEEDS,
                                                    "full, the norm's decisions' run at two more seeds (the norm's "
                                                    "decisions at two more seeds)"),
    "history_norm_decisions_td_off": decisions_stage(NORM_DECISIONS_MEDIUM, "norm_td_off", NORM_POLICY_MORE_SEEDS,
                                                     "full, the medium strategy, the last commit's profile with the "
                                                     "code's and with the paper's replay norm, TD off, with paths "
                                                     "and decisions (the norm's decisions without TD)"),
    "history_norm_decisions_td_normalized": decisions_stage(
        NORM_DECISIONS_MEDIUM, "norm_td_normalized", NORM_POLICY_MORE_SEEDS,
        "full, the medium strategy, the last commit's profile with the code's and with the paper's replay norm, "
        "TD's prediction normalised, with paths and decisions (the norm's decisions with TD's prediction "
        "normalised)"),
    "history_norm_decisions_td_normalized_again": decisions_stage(
        NORM_DECISIONS_MEDIUM, "norm_td_normalized", NORM_POLICY_AGAIN_SEEDS,
        "full, the norm's decisions with TD's prediction normalised at two more seeds"),
    "history_norm_decisions_td_normalized_large": decisions_stage(
        full_policy(["large"]), "norm_td_normalized", NORM_POLICY_MORE_SEEDS,
        "full, the large strategy, the last commit's profile with the code's and with the paper's replay norm, "
        "TD's prediction normalised, with paths and decisions (the large scale with TD's prediction normalised)"),
    "history_norm_decisions_td_rates": decisions_stage(
        NORM_DECISIONS_MEDIUM, "norm_td_rates", NORM_POLICY_MORE_SEEDS,
        "full, the medium strategy, the last commit's profile with the code's replay norm at four times TD's rate "
        "and with the paper's at a quarter, with paths and decisions (the TD-rate probe)"),
    "history_norm_decisions_td_rates_again": decisions_stage(NORM_DECISIONS_MEDIUM, "norm_td_rates",
                                                             NORM_POLICY_AGAIN_SEEDS,
                                                             "full, the TD-rate probe at two more seeds"),
    "history_norm_maps": Stage(NORM_MAPS, 10, "norm_3h_both", seeds=NORM_POLICY_MORE_SEEDS, name="final",
                               study="history", tracked=False,
                               label="full, the medium strategy, the norm's decisions' trials with the maps after "
                                     "episodes 5, 25 and 45 (the norm's maps)"),
    "history_norm_maps_again": Stage(NORM_MAPS, 10, "norm_3h_both", seeds=NORM_POLICY_AGAIN_SEEDS, name="final",
                                     study="history", tracked=False,
                                     label="full, the norm's maps' run at two more seeds (the norm's maps at two more "
                                           "seeds)"),
    **overlap_stages("overlap_cut", "the last commit's profile mapped 3 h with the adjacency rule seeing only "
                                    "each step's strongest rates and uncut", "the overlap-cut test"),
    **overlap_stages("overlap_cut_sized", "the overlap-cut test's strongest cut with each scale's adjacency rate "
                                          "raised to its uncut size", "the size-matched cut"),
    "loop_detector_final": Stage(BOTH(FULL), 10, "loop_detector_only", name="final", study="loops",
                                 label="full, the authors' loop detector on the finals' trials"),
}


def stage_outputs(name, kinds=tuple(SHORT)):
    """The merged files a stage writes for `kinds`, in its study's directory:
    {exp1,exp2}_<stage>.h5 for the kinds it runs, and its _networks.h5 where it writes them."""
    st = STAGES[name]
    return [f"{SHORT[kind]}_{name}{part}.h5" for kind in kinds if kind in st.sizes
            for part in ("", "_networks")[:1 + st.networks]]


def untracked_files():
    """(file, stage) of the merged files git does not track, in stage order (stage_outputs),
    below its study's directory (the main study's, results/fidelity/, or its own there):
    every file of a stage git does not track, and every stage's networks (tens of MB each)."""
    return [(f"{st.study + '/' if st.study else ''}{file}", name)
            for name, st in STAGES.items() for file in stage_outputs(name)
            if not st.tracked or file.endswith("_networks.h5")]
