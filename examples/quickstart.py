"""One corrected walk of the shipped `paper` scenario, and its headline numbers."""

import harness

result = harness.run(harness.RunSpec("paper", mode="corrected", seed=0))
m = result.metrics
print(f"fell: {m.fell}; final error {m.final_error.xy_m * 100:.2f} cm, {m.final_error.yaw_rad:+.4f} rad")
print(f"ZMP margin p01 {m.zmp.p01_margin_m * 100:.2f} cm; corrections applied {m.corrections.applied}")
