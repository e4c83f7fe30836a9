"""Learner checkpoints: the weights with everything needed to refuse a mismatch and to resume.

A checkpoint records the model size (name and every width), the input spec (camera and
LiDAR shapes, dataset format), the sensors params the data was rendered with (so the
closed loop renders the same views), the trainer's state (optimiser, schedule, step and
epoch counters, torch RNG) and the training history. Writes are atomic (temporary name, then
rename), so a killed run keeps the last complete checkpoint. Tensors are saved on the CPU, so a
checkpoint trained on a GPU loads on a machine without one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from pipelines.files import atomic_path
from pipelines.learner.params import ModelSize
from pipelines.learner.spec import InputSpec, SpecError
from pipelines.sensors.dataset import file_sha256

CHECKPOINT_FORMAT = "cfd-learner/1"


class CheckpointError(SpecError):
    """A checkpoint that cannot be read or does not fit the model or data it is given (names both)."""


@dataclass
class Checkpoint:
    """A loaded checkpoint: the model (eval mode) and what it was trained with."""

    model: torch.nn.Module
    spec: InputSpec
    size_name: str
    size: ModelSize
    sensors: dict  # SensorsParams the training data was rendered with (JSON)
    meta: dict  # epoch, step, history, data, params...
    raw: dict  # the full saved dict (its train_state resumes a Trainer)
    path: Path
    sha256: str


def on_cpu(value):
    """``value`` with every tensor in it (in dicts, lists and tuples, at any depth) on the CPU; one already there is
    kept as it is (no copy). A state dict stays an OrderedDict with its ``_metadata`` (module versions it loads by)."""
    if isinstance(value, torch.Tensor):
        return value.cpu()
    if isinstance(value, dict):
        out = type(value)((k, on_cpu(v)) for k, v in value.items())
        if hasattr(value, "_metadata"):
            out._metadata = value._metadata
        return out
    if isinstance(value, (list, tuple)):
        return type(value)(on_cpu(v) for v in value)
    return value


def save_checkpoint(path: Path, model, size_name: str, sensors_json: dict, meta: dict,
                    train_state: dict | None = None) -> Path:
    """Write a checkpoint atomically (``train_state``: the Trainer's, to resume); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {
        "format": CHECKPOINT_FORMAT, "size_name": size_name, "size": model.size.model_dump(mode="json"),
        "spec": model.spec.to_json(), "sensors": sensors_json, "meta": meta, "state_dict": on_cpu(model.state_dict()),
        "train_state": on_cpu(train_state),
    }
    with atomic_path(path) as tmp:
        torch.save(doc, tmp)
    return path


def read_checkpoint(path: Path) -> dict:
    """The raw saved dict, checked for its format tag."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        doc = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as e:  # noqa: BLE001 - torch raises many kinds for a damaged file
        raise CheckpointError(f"checkpoint {path} is unreadable: {type(e).__name__}: {e}") from None
    if not isinstance(doc, dict) or doc.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {path}: not a {CHECKPOINT_FORMAT} checkpoint")
    return doc


def check_compatible(doc: dict, path: Path, size_name: str | None = None, size: ModelSize | None = None,
                     spec: InputSpec | None = None) -> None:
    """Refuse a checkpoint of another size or input spec than the one asked for, naming both."""
    saved_spec = InputSpec.from_json(doc["spec"])
    saved_size = ModelSize.model_validate(doc["size"])
    if size is not None and saved_size != size:
        raise CheckpointError(f"checkpoint {path} is of size {doc['size_name']!r} ({_size_text(saved_size)}), "
                              f"the model asked for is {size_name!r} ({_size_text(size)})")
    if spec is not None and saved_spec != spec:
        raise CheckpointError(f"checkpoint {path} was trained on {saved_spec.describe()}; "
                              f"the data / sensors given are {spec.describe()}")


def _size_text(s: ModelSize) -> str:
    return (f"width {s.width}, {s.encoder_layers}+{s.decoder_layers} layers, "
            f"map channels {s.map_channels}, stem {list(s.stem_channels)}, map context {s.map_context!r}, "
            f"target point as {s.target_conditioning!r}")


def load_checkpoint(path: Path, size_name: str | None = None, size: ModelSize | None = None,
                    spec: InputSpec | None = None) -> Checkpoint:
    """Build the model a checkpoint was saved from and load its weights (eval mode)."""
    from pipelines.learner.model import LearnerModel

    path = Path(path)
    doc = read_checkpoint(path)
    check_compatible(doc, path, size_name, size, spec)
    saved_spec = InputSpec.from_json(doc["spec"])
    saved_size = ModelSize.model_validate(doc["size"])
    model = LearnerModel(saved_size, saved_spec)
    try:
        model.load_state_dict(doc["state_dict"])
    except RuntimeError as e:
        raise CheckpointError(f"checkpoint {path}: weights do not fit the model: {str(e).splitlines()[0]}") from None
    model.eval()
    return Checkpoint(model, saved_spec, doc["size_name"], saved_size, doc["sensors"], doc["meta"], doc, path,
                      file_sha256(path))


def resume(path: Path, fingerprint: str, model, trainer) -> list[dict] | None:
    """Resume a killed run: when ``path`` (its ``last.pt``) was saved by the same run (its meta's ``fingerprint``) with
    the trainer's state, load it into ``model`` and ``trainer`` and return the history it recorded; else None."""
    path = Path(path)
    if not path.exists():
        return None
    doc = read_checkpoint(path)
    if doc["meta"].get("fingerprint") != fingerprint or not doc.get("train_state"):
        return None
    model.load_state_dict(doc["state_dict"])
    trainer.load_state(doc["train_state"])
    return doc["meta"]["history"]
