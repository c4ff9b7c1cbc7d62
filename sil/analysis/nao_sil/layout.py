"""Where things are: the checkout's folders the tools read, the bench's programs and the
layout of one run folder (build/sil/<run>/). Every module that drives or reads runs takes
these names from here (standard library only: the run supervisor imports it too).

A run folder holds the run's outputs (RUN_FILES, written by sil-sim and the supervisor),
and may hold make's stamp (OK_STAMP), the report's metrics (METRICS_JSON) and the plant
map's record of the settings it ran (SETS_STAMP); docs/sil.md "Run folder".
"""

import os
import sys

# The checkout: nao_sil/ sits in sil/analysis/.
PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
ANALYSIS_DIR = os.path.dirname(PACKAGE_DIR)
ROOT = os.path.dirname(os.path.dirname(ANALYSIS_DIR))
SCENARIO_DIR = os.path.join(ROOT, "sil", "scenarios")

# One run folder.
TICKS_CSV = "ticks.csv"
QPOS_CSV = "qpos.csv"
RUN_LOG = "run.log.lcm"
RUN_JSON = "run.json"
METRICS_JSON = "metrics.json"
OK_STAMP = ".ok"
SETS_STAMP = ".sets"
RUN_FILES = (TICKS_CSV, QPOS_CSV, RUN_LOG, RUN_JSON)
# What a run folder may hold and still be replaced: a run's outputs, their temporary files,
# make's stamp, the report's metrics and the plant map's stamp. Anything else means --out
# names a folder that is not a run's.
RUN_FOLDER_OK = set(RUN_FILES) | {OK_STAMP, METRICS_JSON, SETS_STAMP}


def in_run(run_dir, name):
    """The path of one of a run folder's files (name: one of the names above)."""
    return os.path.join(run_dir, name)


def bin_dir():
    """The bench's programs: $SIL_BIN_DIR, else the checkout's build/sil/."""
    return os.environ.get("SIL_BIN_DIR") or os.path.join(ROOT, "build", "sil")


def scene():
    """The MuJoCo scene: $SIL_SCENE, else the checkout's models/scene.xml."""
    return os.environ.get("SIL_SCENE") or os.path.join(ROOT, "models", "scene.xml")


def command(name):
    """The command line that starts one of this package's commands (sil/analysis/NAME)."""
    return [sys.executable, os.path.join(ANALYSIS_DIR, name)]
