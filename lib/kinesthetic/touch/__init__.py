"""Touch (Ch. 5-7): references, the closed loop, detection, residual detectors, contact tasks,
contact sign, mapping, Monte-Carlo statistics.
"""
