"""aalc-gym: active ride control of the JEFF(B) air cushion landing craft."""

__version__ = "0.1.0"
