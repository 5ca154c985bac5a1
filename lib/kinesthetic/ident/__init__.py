"""Identification (Ch. 6.3-6.4, 7.5.3): conditioning, ARX fits, structure, residual tests,
model quality, reduction, free decay.
"""
