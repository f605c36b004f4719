"""Scenario versions depend on the fidelity (twin/versions.py): each edit flags exactly the runs it can change.

A ``[physics]`` edit or an edit of a scene file the twin is composed from changes the physics version only
(abstract runs stay resumable); an abstract fact changes both.  Files without a ``[physics]`` table keep the
whole-file digest they always had, and the files the physics version digests are the files the arena reads.
"""

import re
import shutil
from pathlib import Path

import pytest
from dm_control import mjcf

from twin import arena, registry, versions
from twin.scenario import ScenarioFileError, scenario_dir


def _versions(path):
    item = registry.entry(str(path))
    return item.version_for("abstract"), item.version_for("physics")


def _copy(tmp_path, name="warehouse-a.toml", edit=lambda t: t):
    path = tmp_path / name
    path.write_text(edit((scenario_dir() / name).read_text()))
    return path


def test_a_physics_edit_changes_the_physics_version_only(tmp_path):
    before = _versions(_copy(tmp_path))
    after = _versions(_copy(tmp_path, edit=lambda t: re.sub(r"\ntimestep = [0-9.]+", "\ntimestep = 0.004", t)))
    assert after[0] == before[0] and after[1] != before[1]


def test_a_scene_file_edit_changes_the_physics_version_only(tmp_path, monkeypatch):
    before = _versions(_copy(tmp_path))
    scenes = tmp_path / "scenes"
    shutil.copytree(arena.scenes_dir(), scenes)
    clamp = scenes / "objects" / "clamp.xml"
    clamp.write_text(clamp.read_text().replace('friction="1 0.005 0.0001"', 'friction="0.9 0.005 0.0001"'))
    monkeypatch.setattr(arena, "scenes_dir", lambda: scenes)
    after = _versions(_copy(tmp_path))
    assert after[0] == before[0] and after[1] != before[1]


def test_an_abstract_fact_edit_changes_both_versions(tmp_path):
    before = _versions(_copy(tmp_path))
    after = _versions(_copy(tmp_path, edit=lambda t: t.replace("delivery = 100.0", "delivery = 101.0")))
    assert after[0] != before[0] and after[1] != before[1]


def test_the_physics_version_follows_the_robots_chosen():
    item = registry.entry("warehouse-a")
    assert item.version_for("physics", {"mobile": "turtlebot3_waffle_pi"}) != item.version_for("physics")


def test_a_file_without_physics_keeps_its_whole_file_digest():
    path = scenario_dir() / "box-pushing.toml"
    assert registry.entry("box-pushing").version.endswith("+" + versions.digest(path.read_bytes()))


def test_the_physics_version_digests_every_file_the_arena_is_composed_from(monkeypatch):
    read = []
    from_path = mjcf.from_path
    monkeypatch.setattr(mjcf, "from_path", lambda path, *a, **k: read.append(path) or from_path(path, *a, **k))
    arena.compose("warehouse-c")
    assert {"warehouse.xml", "table.xml", "clamp.xml", "fetch.xml", "turtlebot2.xml"} <= {Path(p).name for p in read}
    assert set(read) <= {str(p) for p in arena.scene_files("warehouse-c")}


def test_a_physics_table_written_as_dotted_keys_is_a_clear_error(tmp_path):
    path = _copy(tmp_path, "box-pushing.toml", lambda t: t.replace("\n[", "\nphysics.timestep = 0.02\n\n[", 1))
    with pytest.raises(ScenarioFileError, match=r"\[physics\] table must be written as table headers"):
        registry.entry(str(path)).version_for("abstract")
