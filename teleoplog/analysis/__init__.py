"""Analysis of logs: diff, metrics, the paper's tables."""
