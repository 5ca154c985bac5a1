"""The ledger: the dissertation's printed numbers, closing tables, the collected ledger."""
