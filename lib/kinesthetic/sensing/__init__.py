"""Sensing (Ch. 3, 5): static sensor fits, Lyapunov I-control, the published Ch. 5 setup."""
