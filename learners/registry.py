"""Learner names → learner classes (imported on first use)."""

from __future__ import annotations

import difflib
import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from learners.base import Learner

LEARNERS: dict[str, str] = {
    "mac_iac": "learners.mac_iac:MacIAC",
    "mac_cac": "learners.mac_cac:MacCAC",
    "naive_mac_iacc": "learners.naive_mac_iacc:NaiveMacIACC",
    "mac_iaicc": "learners.mac_iaicc:MacIAICC",
    "mac_dec_q": "learners.mac_dec_q:MacDecQ",
    "mac_cen_q": "learners.mac_cen_q:MacCenQ",
    "macdec_ddrqn": "learners.macdec_ddrqn:MacDecDDRQN",
    "parallel_macdec_ddrqn": "learners.parallel_macdec_ddrqn:ParallelMacDecDDRQN",
}


class UnknownLearnerError(ValueError):
    pass


def learner_names() -> list[str]:
    return list(LEARNERS)


def learner_class(name: str) -> "type[Learner]":
    if name not in LEARNERS:
        close = difflib.get_close_matches(name, LEARNERS, n=2, cutoff=0.5)
        hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        raise UnknownLearnerError(f"unknown learner {name!r}{hint} (known: {', '.join(LEARNERS)})")
    module, cls = LEARNERS[name].split(":")
    return getattr(importlib.import_module(module), cls)
