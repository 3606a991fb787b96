"""ngf: the nonlocal granular fluidity model of dense granular flow, steady and verified."""

__version__ = "0.1.0"
