"""A course's own derivations: the guide's DC motor."""
