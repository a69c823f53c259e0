"""The figure-5 recipe: the plant and the blocks of the paper's figure 5, wired once.

Imports only ``heavyarm.systems`` and Drake; the experiment room builds on it, never the reverse.
"""
