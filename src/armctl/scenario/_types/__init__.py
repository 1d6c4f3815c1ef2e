"""The types a scenario names: the registry of controllers and references, and the laws' metric and figure families."""
