"""Macro-action digital twin benchmark: asynchronous multi-robot scenarios at two fidelities."""

from twin.core import Decision, Domain, MacroEngine
from twin.registry import make, scenario_ids

__all__ = ["Decision", "Domain", "MacroEngine", "make", "scenario_ids"]
