"""The study: test protocol, the experiments' pipeline, results, verdicts and sensitivity."""
