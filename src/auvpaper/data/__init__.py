"""HDF5 demonstrations and traces."""

from auvpaper.data.demos import DemoFileError, Demonstrations, inspect, load_demos, write_demos

__all__ = ["DemoFileError", "Demonstrations", "inspect", "load_demos", "write_demos"]
