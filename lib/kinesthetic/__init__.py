"""kinesthetic — kinesthetic touch for soft robotic fingers.

Reproduces and extends M. Boivin, "Study of Kinesthetic Feedback Control for Compliant
Proprioceptive Touch for Soft Robotic Finger-like Actuators" (UC Santa Cruz, 2021).
The notebooks under ``notebooks/`` import from this package; see README.md for the chain.
"""

from kinesthetic.paths import ROOT

__all__ = ["ROOT"]
__version__ = "0.1.0"
