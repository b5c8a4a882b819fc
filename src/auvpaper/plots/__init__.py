"""Figures and tables, drawn from files or from package results (never by training)."""
