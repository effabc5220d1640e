"""Drake co-simulation harness for closed-loop humanoid trajectory following.

The controller lives in Rust (`harness._core`); this package builds the Drake
plant, runs the loop, and measures and records what happens. A notebook needs:

- `RunSpec` (with `Mode`, `Plant`, `Validator`): one run, checked when made;
- `run(spec)` and `execute(specs)`: walk it, or many, into `RunResult`s;
- `Metrics`: a run's `metrics.json`, typed (`Metrics.from_json(path)`).

Importing `harness` loads neither Drake nor matplotlib.
"""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"
SCENARIOS_DIR = MODELS_DIR / "scenarios"

from harness.api import RunResult, execute, run  # noqa: E402
from harness.engine import Interrupted  # noqa: E402
from harness.expectations import CheckReport, check  # noqa: E402
from harness.results import Metrics  # noqa: E402
from harness.spec import Mode, Plant, RunSpec, SpecError, Validator  # noqa: E402

__all__ = [
    "CheckReport",
    "Interrupted",
    "Metrics",
    "Mode",
    "Plant",
    "RunResult",
    "RunSpec",
    "SpecError",
    "Validator",
    "check",
    "execute",
    "run",
]
