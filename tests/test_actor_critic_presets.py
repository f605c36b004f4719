"""Mac-IAICC's Warehouse presets run the reference's protocol, not only its hyper-parameters.

MacroMARL's ``pg_based_main.py`` trains every batch on the first ``train_freq``
episodes to finish on its ``n_env`` lockstep environments and evaluates by
sampling the policy without ε (benchmarks/RESULTS.md, "Mac-IAICC against the
reference, line by line").  A preset that left either at the runner's default
("every" episode to its end, greedy evaluation) trained and scored another protocol.
"""

import pytest

from learners.presets import resolve_setup


@pytest.mark.parametrize("scenario", ["warehouse-c", "warehouse-e"])
def test_warehouse_presets_collect_first_finished_and_evaluate_sampled(scenario):
    setup = resolve_setup("mac_iaicc", scenario)
    assert setup.preset == f"mac_iaicc/{scenario}"
    assert setup.run.collection == "first-finished"
    assert setup.run.eval_mode == "sample"
    assert setup.run.slots == setup.run.episodes_per_train     # --n_env equals --train_freq in both commands
