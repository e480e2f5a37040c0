"""MJCF assets of the environments (``puma560.xml`` is written by
:mod:`drrac_gym.robots.puma560.generate`)."""
