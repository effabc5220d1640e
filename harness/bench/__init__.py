"""Benchmarks that print figures (median and p99), never assert them:
`ik` (our inverse geometry against Drake's and Pink's), `sim` (the loop
against the bare plant) and `sweep` (throughput per engine)."""
