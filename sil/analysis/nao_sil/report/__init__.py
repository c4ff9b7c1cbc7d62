"""The report of a set of runs: metrics, plots, report.md, videos, docs figures."""
