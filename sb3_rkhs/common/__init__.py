"""The actor-critic loop pieces shared by every kernel controller."""
