"""Abstract domains of the thesis, one module each; scenario facts come from ``scenes/scenarios``."""
