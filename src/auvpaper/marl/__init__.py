"""Adapters of the batched formation environment to MARL libraries (TorchRL, BenchMARL).

Optional: these modules need the ``benchmarl`` extra (torchrl, tensordict); nothing else in the
package imports them. They sit above ``auvpaper.env`` so that the environment itself imports no
torch (the package's layering, tests/test_layering.py).
"""
