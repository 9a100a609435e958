"""Two-way SPH–iDEM coupling: grain boundary particles, fluid loads, the coupled step."""

from .coupled_step import CoupledSystem

__all__ = ["CoupledSystem"]
