"""The lecture's derivations, one module per topic, in lecture order (ids topic/claim, as the notes and `controlproofs list` show them)."""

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

#: The lecture's sections, each by the topic that opens it.
SECTIONS = {
    "first_order.feedforward": "A. The first-order plant (an underwater vehicle in surge)",
    "double_integrator.position_only": "B. The double integrator (position $x_1$, velocity $x_2$)",
    "high_gain.double_integrator": "C. High-gain feedback on the double integrator, and sliding modes",
    "high_gain.actuator": "D. Actuator limits (the lecture's closing \"future direction\")",
}
