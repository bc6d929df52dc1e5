# Names, wildcard constraints and input functions shared by the rules.
import sys
from pathlib import Path

from wooedtw.study.config import check_config
from wooedtw.study.layout import Results
from wooedtw.study import physio_sessions as _physio

# the run's folders: results/ and logs/, or a config's own (config/tiny.yaml), so that
# one config's run leaves another's untouched
RESULTS = config["results"]
LOGS = config["logs"]
# the results folder's layout (every path below comes from it)
LAYOUT = Results(RESULTS)

ACTIONS = [a["name"] for a in config["actions"]]
ACTION_CONFIG = {a["name"]: a for a in config["actions"]}
if len(ACTION_CONFIG) != len(ACTIONS):
    raise ValueError(f"actions: names must be unique, got {ACTIONS}")
FOLDS = list(range(config["folds"]["n"]))
# CMA-ES searches beyond the first (its seed's weights are the fold's weights-cma.json)
EXTRA_SEEDS = [config["cma"]["seed"] + k for k in range(1, config["cma"]["seeds"])]
FIGURES = [
    "fig2_dtw_vs_oe",
    "fig3_example",
    "fig4_oe_variants",
    "fig5_weights",
    "joint_weights",
    "cma_convergence",
    "latency",
    "end_error",
]
# what each figure shows, as the report lists it
FIGURE_TITLES = {
    "fig2_dtw_vs_oe": "Fig. 2: offline DTW against OE-DTW by fraction observed",
    "fig3_example": "Fig. 3: one alignment on the cost matrix",
    "fig4_oe_variants": "Fig. 4: OE-DTW, diagonal penalty, path-length weighting",
    "fig5_weights": "Fig. 5: variance against CMA-ES joint weights",
    "joint_weights": "joint weights per fold",
    "cma_convergence": "CMA-ES convergence per fold",
    "latency": "time per frame of the online update",
    "end_error": "matched reference frame against the known time warp",
    "ablation": "the ablation grid: weights x recursion",
    "extensions": "the extensions against oe-cma and wooe",
}
# actions whose segments are cut from a signal get the segment-signal figure too
SIGNAL_ACTIONS = [
    a
    for a in ACTIONS
    if ACTION_CONFIG[a]["source"] in ("ui-prmd", "c3d", "asf-amc")
    and not ACTION_CONFIG[a].get("annotations")
]
# actions read from real continuous sessions: executions, templates and sessions
PHYSIO_ACTIONS = [a for a in ACTIONS if ACTION_CONFIG[a]["source"] == "physio-imu"]
OTHER_ACTIONS = [a for a in ACTIONS if a not in PHYSIO_ACTIONS]


# every settings section built once: a bad value stops the run here, before any job,
# naming its key path (the schema has checked the rest)
check_config(config)
ABLATION = config["ablation"]
SESSIONS = config["sessions"]["enabled"]
LIVE = config["sessions"]["name"]
LIVE_ACTIONS = config["sessions"]["actions"] or ACTIONS
if set(LIVE_ACTIONS) - set(ACTIONS):
    raise ValueError(
        f"sessions.actions: {sorted(set(LIVE_ACTIONS) - set(ACTIONS))} are not actions"
    )
CONTINUOUS = config["continuous"]["enabled"]
CONTINUOUS_NAME = config["continuous"]["name"]
CONTINUOUS_ACTIONS = config["continuous"]["actions"] or PHYSIO_ACTIONS
# the continuous study's parts, a job each; the session part where template sessions
# give more templates
CONTINUOUS_PARTS = _physio.PARTS
if not any(ACTION_CONFIG[a].get("found_templates", 0) for a in CONTINUOUS_ACTIONS):
    CONTINUOUS_PARTS = tuple(p for p in _physio.PARTS if p != "session")
if CONTINUOUS and set(CONTINUOUS_ACTIONS) - set(PHYSIO_ACTIONS):
    raise ValueError(
        f"continuous.actions: {sorted(set(CONTINUOUS_ACTIONS) - set(PHYSIO_ACTIONS))} are not "
        "physio-imu actions"
    )
if CONTINUOUS and not CONTINUOUS_ACTIONS:
    raise ValueError("continuous.enabled: needs physio-imu actions")
RECORDINGS = config["recordings"]["enabled"]
RECORDINGS_NAME = config["recordings"]["name"]
COUNTING = config["counting"]["enabled"]
COUNTING_NAME = config["counting"]["name"]
if not ACTIONS and not RECORDINGS and not COUNTING:
    raise ValueError(
        "actions: none, and neither the recordings nor the counting study is enabled: "
        "nothing to run"
    )
ASSESS = config["assessment"]["enabled"]
ASSESSED = config["assessment"]["name"]
ASSESS_ACTIONS = config["assessment"]["actions"] or ACTIONS
if set(ASSESS_ACTIONS) - set(ACTIONS):
    raise ValueError(
        f"assessment.actions: {sorted(set(ASSESS_ACTIONS) - set(ACTIONS))} are not actions"
    )
from wooedtw.study import scoring as _scoring

# the methods whose scores each further CMA-ES seed moves
SEEDED = list(_scoring.SEEDED)
# the grid's recursions that need CMA-ES weights of their own (the paper's are "plw")
GRID_CMA = list(_scoring.GRID_CMA) if ABLATION else []
if ABLATION:
    FIGURES.append("ablation")
# where the figures and publish read the scores: the grid's own tables with the grid
TABLES = f"{RESULTS}/{{action}}/grid" if ABLATION else f"{RESULTS}/{{action}}"
EXTENDED = config["extensions"]["enabled"]
if EXTENDED and not ABLATION:
    raise ValueError("extensions: enabled needs ablation: true (they are rows of its grid)")
# the extensions' CMA-ES runs: representation-recursion
FEATURE_CMA = [f"{f}-{r}" for f, r in _scoring.EXTENSION_CMA] if EXTENDED else []
if EXTENDED:
    FIGURES.append("extensions")

if config["latency"].get("fold", 0) >= config["folds"]["n"]:
    raise ValueError(
        f"latency.fold: {config['latency']['fold']} is not a fold (folds.n = "
        f"{config['folds']['n']})"
    )


wildcard_constraints:
    action="|".join(ACTIONS),
    fold=r"\d+",
    seed=r"\d+",
    recursion="plain|diagonal|sym2",
    features="turning|pca",
    frecursion="plain|plw",


def source_of(wildcards):
    """The data source of an action, with the UI-PRMD path filled in."""
    src = dict(ACTION_CONFIG[wildcards.action])
    if src["source"] == "ui-prmd" and not src.get("path"):
        src["path"] = config["uiprmd_path"]
    if src["source"] == "physio-imu" and not src.get("path"):
        src["path"] = config["physio_path"]
    return src


def segment_figure(wildcards):
    """The segment-signal figure of an action whose segments come from a signal."""
    if wildcards.action in SIGNAL_ACTIONS:
        return [f"{RESULTS}/{wildcards.action}/figures/segments.png"]
    return []


def band_tempo_figure(wildcards):
    """The band-on-other-tempos figure of an action, with the extensions."""
    return [f"{RESULTS}/{wildcards.action}/figures/band_tempo.png"] if EXTENDED else []


def live_inputs(wildcards):
    """What the sessions study reads of every action's finished study (named inputs of
    wooedtw.study.layout.ActionFiles, which the script reads back)."""
    cfg = config["sessions"]
    # the follower's weights (optimised for its recursion), the assessor's (the paper's)
    variants = {cfg["recursion"]} | ({"plw"} if cfg["assess"] else set())
    variants |= {"turning-plain"} if cfg["turning"] else set()
    files = {}
    for a in LIVE_ACTIONS:
        files.update(
            LAYOUT.action_files(a, FOLDS, sorted(variants), incorrect=cfg["assess"]).named()
        )
    return files


def continuous_inputs(wildcards):
    """What a part of the continuous sessions study reads of every physio-imu action's
    study: the population part its CMA-ES weights too, the others the templates and
    sessions alone (so they run beside CMA-ES)."""
    return continuous_files(wildcards.part)


def continuous_files(part):
    """`continuous_inputs` of part `part` (the levers read the own part's)."""
    files = {}
    population = part == "population"
    for a in CONTINUOUS_ACTIONS:
        variant = [config["continuous"]["recursion"]] if population else []
        folds = FOLDS if population else []
        files.update(LAYOUT.action_files(a, folds, variant, continuous=True).named())
    return files


def recordings_annotations(wildcards):
    """The annotation table of the recordings study: the configured one, or the
    repetitions found in its segments."""
    if config["recordings"]["annotations"]:
        return config["recordings"]["annotations"]
    return f"{RESULTS}/{RECORDINGS_NAME}/repetitions.csv"


def incorrect_source(wildcards):
    """The source of an action's incorrect executions: the same source, read for them."""
    src = source_of(wildcards)
    src["correctness"] = "incorrect"
    if src["source"] == "ui-prmd":
        src["min_share"] = config["assessment"]["min_share"]
    elif src["source"] != "synthetic":
        raise ValueError(
            f"assessment: {wildcards.action}: source {src['source']!r} has no incorrect "
            "executions (ui-prmd and synthetic have)"
        )
    return src


def assessment_inputs(wildcards):
    """What the assessment study reads of every assessed action's finished study."""
    files = {}
    for a in ASSESS_ACTIONS:
        files.update(LAYOUT.action_files(a, FOLDS, incorrect=True).named())
    return files


def cma_settings(wildcards):
    cma = dict(config["cma"])
    cma.pop("seeds", None)  # a study's setting: one search runs one seed
    if not cma.get("fractions"):
        cma["fractions"] = config["scoring"]["fractions"]
    return cma


def per_fold(pattern):
    def files(wildcards):
        return expand(pattern, action=wildcards.action, fold=FOLDS)

    return files


def per_seed(pattern):
    """The score tables of each further CMA-ES seed (cma.seeds), as inputs named
    seed_<seed>."""

    def files(wildcards):
        return {
            f"seed_{s}": expand(pattern, action=wildcards.action, fold=FOLDS, seed=s)
            for s in EXTRA_SEEDS
        }

    return files


def grid_weights(wildcards):
    """CMA-ES weights of the ablation grid's other recursions and of the extensions
    (none without ablation)."""
    return {
        f"cma_{r}": f"{RESULTS}/{wildcards.action}/fold-{wildcards.fold}/weights-cma-{r}.json"
        for r in GRID_CMA + FEATURE_CMA
    }


def methods():
    """Method names to score: the paper's six, or the whole ablation grid (with the
    extensions)."""
    from wooedtw.study.scoring import EXTENSIONS, GRID, METHODS

    return list(GRID if ABLATION else METHODS) + (list(EXTENSIONS) if EXTENDED else [])


# `snakemake --cores 1 publish` (rules/publish.smk): where parts go, and their stamps
from wooedtw.study import provenance as _provenance
from wooedtw.study import publish as _publish

PUBLISH = config["publish_dir"]
PUBLISHED = _publish.fingerprints(config)
# the files the user gave: the default config, read first, is the base of every run
CONFIGFILES = [
    Path(c).name
    for c in workflow.configfiles
    if Path(c).resolve() != Path(workflow.basedir, "config", "config.yaml").resolve()
]


# every folder of results/ a run writes (its actions', its enabled studies'): each gets
# the record of what made it (rules/provenance.smk), which publish copies along
PARTS = ACTIONS + [
    name
    for name, enabled in (
        (LIVE, SESSIONS),
        (ASSESSED, ASSESS),
        (CONTINUOUS_NAME, CONTINUOUS),
        (RECORDINGS_NAME, RECORDINGS),
        (COUNTING_NAME, COUNTING),
    )
    if enabled
]
RECORD = _provenance.RECORD


def published(name, files=None, folders=None):
    """The params of a publish rule: what to copy into part `name`, and its stamp."""
    return {
        # every part carries the record of what made it (rules/provenance.smk)
        "files": {**(files or {}), RECORD: f"{RESULTS}/{name}/{RECORD}"},
        "folders": folders or {},
        "fingerprint": PUBLISHED.get(name, ""),  # "" for a study this config does not run
        "configfiles": CONFIGFILES,
    }
