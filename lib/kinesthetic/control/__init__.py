"""Control (Ch. 6.4, 7.5.4): controllers, root-locus tuning, design checks, z-plane, C export, firmware."""
