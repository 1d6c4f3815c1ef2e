"""Running a scenario: building its objects, the runners of each kind, sweeps and their members."""
