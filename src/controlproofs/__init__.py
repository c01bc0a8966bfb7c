"""controlproofs: derive a control lecture's proofs with SymPy and check them by simulation."""
