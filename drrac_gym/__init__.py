"""drrac-gym: singularity-robust resolved-acceleration control environments on MuJoCo."""

__version__ = "0.1.0"
