"""The arm's URDF (``heavy_long_arm.urdf``) and its generator, shipped as package data."""
