"""params.yaml validation: every bad value stops the run with a message naming the key and the file."""

from __future__ import annotations

import pytest
import yaml

from pipelines.params import ParamsError, load_params

from .conftest import REPO


def write(tmp_path, mutate):
    doc = yaml.safe_load((REPO / "params.yaml").read_text())
    mutate(doc)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_repo_params_and_every_profile_validate():
    doc = yaml.safe_load((REPO / "params.yaml").read_text())
    assert load_params(REPO / "params.yaml").profile == "default"
    for name in doc["profiles"]:
        assert load_params(REPO / "params.yaml", profile=name).profile == name


def test_smoke_profile_overlays_only_what_it_names():
    default = load_params(REPO / "params.yaml")
    smoke = load_params(REPO / "params.yaml", profile="smoke")
    assert smoke.towns.train == ["Mini01", "Mini02"] and smoke.towns.test == "Mini03"
    assert smoke.towns.demand.cars_per_hour < default.towns.demand.cars_per_hour
    assert smoke.world.step_length == default.world.step_length  # not overlaid: inherited
    assert smoke.expert == default.expert


@pytest.mark.parametrize("mutate, key, words", [
    (lambda d: d["collect"].__setitem__("log_hzz", 2), "collect.log_hzz", "unknown key"),
    (lambda d: d["world"].__setitem__("step_length", "fast"), "world.step_length", "number"),
    (lambda d: d["towns"]["demand"].__setitem__("cars_per_hour", -5), "towns.demand.cars_per_hour", "greater than or equal"),
    (lambda d: d["towns"].__setitem__("train", ["Town01", "Atlantis"]), "towns.train", "Atlantis"),
    (lambda d: d["towns"].__setitem__("test", "Town01"), "towns", "held out"),
    (lambda d: d["collect"]["task_runner"].__setitem__("kind", "slurm"), "collect.task_runner.kind", "process"),
    (lambda d: d["learner"]["train"].__setitem__("device", "gpu"), "learner.train.device", "auto, cpu, cuda or cuda:N"),
    (lambda d: d["evaluate"].__setitem__("device", "cuda:one"), "evaluate.device", "not 'cuda:one'"),
    (lambda d: d["evaluate"].__setitem__("learner_control_hz", 3.0), "evaluate.learner_control_hz", "does not divide"),
    (lambda d: d["evaluate"].__setitem__("control_hz", 20.0), "evaluate.control_hz", "does not divide"),
    (lambda d: d["evaluate"].__setitem__("learner_perceive_every", 0), "evaluate.learner_perceive_every",
     "greater than or equal to 1"),
])
def test_bad_values_name_key_and_file(tmp_path, mutate, key, words):
    path = write(tmp_path, mutate)
    with pytest.raises(ParamsError) as e:
        load_params(path)
    msg = str(e.value)
    assert str(path) in msg and key in msg and words in msg
    assert "\n" not in msg


def test_unknown_profile_and_missing_file(tmp_path):
    with pytest.raises(ParamsError, match="profile: 'nope' is not defined"):
        load_params(REPO / "params.yaml", profile="nope")
    with pytest.raises(ParamsError, match="does not exist"):
        load_params(tmp_path / "absent.yaml")


def test_bad_value_inside_a_profile_is_caught(tmp_path):
    path = write(tmp_path, lambda d: d["profiles"]["smoke"]["towns"]["demand"].__setitem__("pedestrians_per_hour", -1))
    load_params(path)  # the default profile does not read the overlay
    with pytest.raises(ParamsError, match="towns.demand.pedestrians_per_hour"):
        load_params(path, profile="smoke")


@pytest.mark.parametrize("key", ["seeds", "arms"])
def test_a_profile_cannot_set_the_lists_dvc_expands(tmp_path, key):
    path = write(tmp_path, lambda d: d["profiles"]["smoke"].setdefault("finetune", {}).__setitem__(key, [0]))
    with pytest.raises(ParamsError, match=f"sets finetune.{key}: DVC expands"):
        load_params(path)


def test_no_string_in_params_changes_type_when_unquoted():
    """`dvc exp run -S` rewrites params.yaml and drops quotes: every string must read back as itself unquoted
    (a bare off, yes, no or null would come back as a boolean or None)."""
    def strings(node, path=""):
        if isinstance(node, dict):
            for k, v in node.items():
                yield from strings(v, f"{path}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                yield from strings(v, f"{path}[{i}]")
        elif isinstance(node, str):
            yield path, node

    found = list(strings(yaml.safe_load((REPO / "params.yaml").read_text())))
    assert found
    misread = [(p, v, yaml.safe_load(v)) for p, v in found if yaml.safe_load(v) != v]
    assert not misread, misread


def test_learners_drive_their_own_route_sets_unless_told():
    from flows.evaluate import with_overrides

    ep = load_params(REPO / "params.yaml", profile="default").evaluate.model_copy(
        update={"route_kinds": ["long", "short", "tiny"], "learner_route_kinds": ["short"]})
    assert with_overrides(ep, agents=["expert"]).route_kinds == ["long", "short", "tiny"]
    assert with_overrides(ep, agents=["learner"], checkpoint="m.pt").route_kinds == ["short"]
    assert with_overrides(ep, agents=["learner"], checkpoint="m.pt", route_kinds=["tiny"]).route_kinds == ["tiny"]
    assert with_overrides(ep.model_copy(update={"learner_route_kinds": None}), agents=["learner"],
                          checkpoint="m.pt").route_kinds == ["long", "short", "tiny"]
    ep = ep.model_copy(update={"replay": True, "learner_replay": False})
    assert with_overrides(ep, agents=["expert"]).replay and not with_overrides(ep, agents=["learner"], checkpoint="m").replay
    assert with_overrides(ep.model_copy(update={"learner_replay": True}), agents=["learner"], checkpoint="m").replay
    assert not with_overrides(ep, agents=["expert"], replay=False).replay


def test_cf_arms_are_the_arms_but_finetuned():
    from pydantic import ValidationError

    from pipelines.learner.params import FinetuneParams

    fp = FinetuneParams()
    assert fp.arms == ["finetuned", "cfdriver", "cfdriver_matched", "random"] and fp.cf_share == 0.122
    assert fp.cf_arms == ["cfdriver", "cfdriver_matched", "random"]
    assert FinetuneParams(arms=["finetuned", "cfdriver"], cf_arms=["cfdriver"]).cf_arms == ["cfdriver"]
    with pytest.raises(ValidationError, match="cf_arms"):
        FinetuneParams(arms=["finetuned", "cfdriver"])
    with pytest.raises(ValidationError, match="must hold finetuned"):
        FinetuneParams(arms=["cfdriver"], cf_arms=["cfdriver"])
