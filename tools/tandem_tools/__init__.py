"""Tandem's Python tools around the LCM interface: tandem-goal, plot-log, record-test-logs."""
