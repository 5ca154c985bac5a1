"""Simulation (the virtual lab): plants, scenes, the dataset generators, batch simulation."""
