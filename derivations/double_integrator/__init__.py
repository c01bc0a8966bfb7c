"""Section B: the double integrator $x_1' = x_2$, $x_2' = u + d$ (position $x_1$, velocity $x_2$)."""
