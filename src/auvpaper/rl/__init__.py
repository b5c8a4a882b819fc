"""Learners: the one PPO (IPPO, experts) and, later, the discriminator and behaviour cloning."""
