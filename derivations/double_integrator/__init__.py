"""Section B: the double integrator x1' = x2, x2' = u + d (position x1, velocity x2)."""
