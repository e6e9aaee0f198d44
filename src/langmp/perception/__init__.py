"""Perception: from an RGB-D frame to labeled 3D object poses and the scene description."""
