"""Checkpoints: written atomically, read with clear errors, checked against the scenario they are used on."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch

FORMAT = "macro-twin-checkpoint"
FORMAT_VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint that cannot be read, or does not fit the scenario it is used with."""


def save(path: Path, payload: dict[str, Any]) -> None:
    """Write to a temporary file beside ``path``, then rename over it: a crash leaves the old one intact."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        torch.save({"format": FORMAT, "format_version": FORMAT_VERSION, **payload}, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def load(path: Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint file {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch.load fails in many ways on a file that is not a checkpoint
        raise CheckpointError(f"cannot read checkpoint {path}: {type(exc).__name__}: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a macro-twin checkpoint")
    if payload.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{path} has checkpoint format version {payload.get('format_version')}, "
                              f"this version reads {FORMAT_VERSION}")
    return payload


def scenario_facts(env, spec) -> dict[str, Any]:
    """What a policy depends on: scenario id and version, agents, observation and action sizes."""
    return {
        "id": env.scenario_id,
        "version": env.version,
        "options": dict(env.options),
        "agents": list(spec.agents),
        "obs_sizes": list(spec.obs_sizes),
        "n_actions": list(spec.n_actions),
        "state_size": spec.state_size,
    }


def mismatches(saved: dict[str, Any], current: dict[str, Any]) -> tuple[list[str], list[str]]:
    """(differences that make the policy unusable, differences that only change the task)."""
    fatal, soft = [], []
    for key in ("agents", "obs_sizes", "n_actions", "state_size"):
        if saved.get(key) != current.get(key):
            fatal.append(f"{key}: checkpoint {saved.get(key)} vs scenario {current.get(key)}")
    for key in ("id", "version", "options"):
        if saved.get(key) != current.get(key):
            soft.append(f"{key}: checkpoint {saved.get(key)!r} vs scenario {current.get(key)!r}")
    return fatal, soft
