"""Sections C and D: high-gain feedback on the double integrator, sliding modes, actuator limits."""
