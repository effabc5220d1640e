"""Drake co-simulation harness for closed-loop humanoid trajectory following.

The controller lives in Rust (`harness._core`); this package builds the Drake
plant, runs the loop, and measures and records what happens.
"""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"
HRP2_URDF = MODELS_DIR / "hrp2" / "hrp2.urdf"
HRP2_HALF_SITTING = MODELS_DIR / "hrp2" / "half_sitting.toml"
SCENARIOS_DIR = MODELS_DIR / "scenarios"
