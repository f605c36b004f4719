"""Macro-action digital twin benchmark: asynchronous multi-robot scenarios at two fidelities."""

from twin.core import Decision, Domain, MacroEngine
from twin.registry import make, scenario_ids
from twin.vector import make_vector

__all__ = ["Decision", "Domain", "MacroEngine", "make", "make_vector", "scenario_ids"]
