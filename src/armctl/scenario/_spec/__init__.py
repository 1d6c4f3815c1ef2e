"""The scenario file: its sections and keys, reading, overrides, the robot table, sweep expansion and limits."""
