"""Analyses: pure functions of a closed loop that return a Result carrying its proof steps."""
