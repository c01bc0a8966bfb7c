"""The lecture's derivations, one module per topic, in lecture order (ids as in LECTURE.md)."""

TOPICS = (
    "first_order.feedforward",
    "first_order.p",
    "first_order.pi",
    "first_order.pd",
    "first_order.pid",
    "first_order.high_gain",
    "double_integrator.position_only",
    "double_integrator.velocity_only",
    "double_integrator.noise",
    "double_integrator.pd",
    "double_integrator.twisting",
    "double_integrator.relay",
    "double_integrator.super_twisting",
    "high_gain.double_integrator",
    "high_gain.sliding_mode",
    "high_gain.actuator",
)
