"""slungload: quadrotor with a cable-suspended load: model, fuzzy PID, anti-swing control."""

__version__ = "0.1.0"
