"""One module per command of ``controlproofs`` (:mod:`controlproofs.cli` parses the options and
dispatches): each reads its options and calls the rooms below, where the work lives."""
