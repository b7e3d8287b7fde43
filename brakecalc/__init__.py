"""brakecalc: sizing and pedal-feel prediction for passenger-car hydraulic brake systems."""

__version__ = "0.1.0"
