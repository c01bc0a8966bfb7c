"""The lecture's derivations, one module per topic, in lecture order (ids as in LECTURE.md)."""

TOPICS = (
    "first_order.feedforward",
    "first_order.p",
    "first_order.pi",
    "first_order.pd",
    "first_order.pid",
    "first_order.high_gain",
)
