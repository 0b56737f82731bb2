"""Reductions of raw run outputs to the paper's quantities."""
