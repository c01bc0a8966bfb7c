"""Section A: the first-order plant (an underwater vehicle in surge), $m v' = u - b v |v| + d$."""
