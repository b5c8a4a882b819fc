"""auvpaper: reproduction of Fang et al. (2022), MAGAIL for AUV formation control."""

__version__ = "0.1.0"
