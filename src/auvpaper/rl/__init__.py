"""Learners: PPO over stacked runs (IPPO, MAPPO, the experts, MAGAIL's policies), MAGAIL's
discriminators, behaviour cloning, the compiled updates, the experts' selection, plug-in
methods, and the runs of a named method (``runs``)."""
