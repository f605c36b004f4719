"""Shared test set-up: one torch thread, and the scenario variants every conformance test covers."""

import pytest

import twin
from twin import registry

try:
    import torch

    torch.set_num_threads(1)
except ImportError:
    pass


def scenario_variants() -> list[tuple[str, dict]]:
    """Every scenario, plus its primitive version and a few grid / reward variants."""
    out = []
    for scenario_id in twin.scenario_ids():
        options = registry.entry(scenario_id).options
        out.append((scenario_id, {}))
        if "primitive" in options:
            out.append((scenario_id, {"primitive": True}))
    out += [
        ("box-pushing", {"grid": 4}),
        ("box-pushing", {"grid": 10, "rewards": "corl"}),
        ("box-pushing", {"grid": 14, "primitive": True}),
        ("capture-target", {"grid": 5}),
    ]
    return out


VARIANTS = scenario_variants()
VARIANT_IDS = [f"{s}{''.join(f'-{k}={v}' for k, v in o.items())}" for s, o in VARIANTS]


@pytest.fixture(params=VARIANTS, ids=VARIANT_IDS)
def variant(request):
    return request.param
