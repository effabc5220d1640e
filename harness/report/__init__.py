"""What a run or a study reports: `metrics` (metrics.json), `plots`,
`recording` (run.rrd), and the summaries of `harness compare` and
`harness sweep`."""
