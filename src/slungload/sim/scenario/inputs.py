"""What a scenario reads besides its own file, copied into a results folder and checked.

A results folder reruns bit for bit only if everything its scenario files read is
in it. The files a scenario reads are listed in :data:`FILE_FIELDS` (the fuzzy
tuner, ``controller.tuner = "my.fis"``; trajectories, waypoints included, are
written in the scenario itself). :func:`slungload.sim.scenario.io.saved_scenario_toml` (through
:func:`copy_inputs`) copies each into the folder's ``inputs/``, records it with its
SHA-256 in ``inputs/manifest.json``, and gives the scenario's TOML pointing at the
copy by a path relative to the folder; a run's metadata records the same
(``"inputs"``). A user controller (``kind = "python"``) is code, not a file the
folder can hold: its class, module, distribution and version, and the SHA-256 of
the module's source, are recorded in the run's metadata instead.

Loading a scenario file (:func:`check_copied_inputs`, called by
:func:`slungload.sim.scenario.load_scenario`) that reads a copy in an ``inputs/``
folder with a manifest checks the copy against the SHA-256 recorded there and
refuses a copy that differs or is missing, naming the file; a saved run's user
controller whose installed version or source differs from its
``metadata[_tag].json`` gives a warning (the rerun is then the new code's, which
the folder cannot restore).
"""

from __future__ import annotations

import hashlib
import json
import shutil
import warnings
from pathlib import Path
from typing import Any

from slungload.errors import ConfigError

__all__ = [
    "FILE_FIELDS",
    "INPUTS_FOLDER",
    "MANIFEST",
    "InputChangedWarning",
    "check_copied_inputs",
    "controller_record",
    "copy_inputs",
    "sha256_of",
]

INPUTS_FOLDER = "inputs"
"""Where a results folder keeps its copies of the files its scenarios read."""

MANIFEST = "manifest.json"
"""``inputs/manifest.json``: ``{"files": {NAME: {"sha256", "copied from"}}}`` of the copies."""

FILE_FIELDS = ("controller.tuner",)
"""The scenario fields that name a file to read (every other input is in the scenario)."""


class InputChangedWarning(UserWarning):
    """A user controller's code differs from the one a saved run recorded."""


def sha256_of(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _copy_name(folder: Path, source: Path, digest: str) -> str:
    """``inputs/NAME`` for ``source`` in ``folder``: its own name unless another file has it."""
    rel = f"{INPUTS_FOLDER}/{source.name}"
    there = folder / rel
    if not there.exists() or sha256_of(there) == digest:
        return rel
    return f"{INPUTS_FOLDER}/{source.stem}-{digest[:12]}{source.suffix}"


def _read_manifest(folder: Path) -> dict[str, Any]:
    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    files = data.get("files") if isinstance(data, dict) else None
    return files if isinstance(files, dict) else {}


def copy_inputs(scenario: Any, folder: str | Path) -> tuple[dict[str, str], dict[str, Any]]:
    """Copy the files ``scenario`` reads into ``folder/inputs/`` and record them.

    Parameters
    ----------
    scenario : Scenario
    folder : str or Path
        The results folder being written (it exists).

    Returns
    -------
    references : dict
        ``{field: path of the copy relative to folder}``, e.g. ``{"controller.tuner":
        "inputs/my.fis"}``; written into the saved scenario instead of the original.
    records : dict
        ``{field: {"file", "sha256", "copied from"}}`` for a run's metadata, plus
        ``"controller.class"`` (:func:`controller_record`) for a user controller.

    Raises
    ------
    ConfigError
        A file the scenario reads cannot be read (naming the field and the file).
    """
    from slungload._io import write_text_atomic

    folder = Path(folder)
    references: dict[str, str] = {}
    records: dict[str, Any] = {}
    ref = scenario.tuner_path()
    if ref != "paper":
        source = Path(ref)
        try:
            digest = sha256_of(source)
        except OSError as exc:
            raise ConfigError(
                f"{source}: field 'controller.tuner': cannot read the file to copy it into "
                f"the results folder: {exc.strerror or exc}"
            ) from None
        rel = _copy_name(folder, source, digest)
        inputs = folder / INPUTS_FOLDER
        inputs.mkdir(exist_ok=True)
        if not (folder / rel).exists():
            shutil.copyfile(source, folder / rel)
        record = {"sha256": digest, "copied from": str(source.absolute())}
        files = _read_manifest(inputs)
        if files.get(Path(rel).name) != record:
            files[Path(rel).name] = record
            text = json.dumps({"files": dict(sorted(files.items()))}, indent=2) + "\n"
            write_text_atomic(inputs / MANIFEST, text)
        references["controller.tuner"] = rel
        records["controller.tuner"] = {"file": rel, **record}
    if scenario.controller.kind == "python" and scenario.controller.class_path:
        records["controller.class"] = controller_record(scenario.controller.class_path)
    return references, records


def controller_record(class_path: str) -> dict[str, Any]:
    """What a user controller ``"package.module:Name"`` is: module, distribution, version, hash.

    ``distribution`` and ``version`` are those of the installed package that holds
    the module (None for a module found on the path, not installed); ``sha256`` is
    that of the module's source file (None when it has none or cannot be imported).
    """
    import importlib
    import importlib.metadata as md

    module = class_path.partition(":")[0]
    top = module.partition(".")[0]
    dists = md.packages_distributions().get(top) or []
    dist = dists[0] if dists else None
    version = None
    if dist is not None:
        try:
            version = md.version(dist)
        except md.PackageNotFoundError:  # pragma: no cover - listed, but not found
            version = None
    digest = None
    try:
        source = getattr(importlib.import_module(module), "__file__", None)
        if source:
            digest = sha256_of(source)
    except (ImportError, OSError):
        digest = None
    return {
        "class": class_path,
        "module": module,
        "distribution": dist,
        "version": version,
        "sha256": digest,
    }


def _metadata_of(scenario_file: Path) -> Path | None:
    """``metadata[_tag].json`` beside ``scenario[_tag].toml`` (None for other names)."""
    name = scenario_file.name
    if not (name.startswith("scenario") and name.endswith(".toml")):
        return None
    tag = name.removeprefix("scenario").removesuffix(".toml")
    return scenario_file.with_name(f"metadata{tag}.json")


def check_copied_inputs(scenario_file: str | Path, scenario: Any) -> None:
    """Refuse a saved scenario whose copied inputs changed since they were saved.

    Every file ``scenario`` reads from an ``inputs/`` folder with a
    ``manifest.json`` (a results folder's copy) must exist and have the SHA-256
    recorded there. For ``FOLDER/scenario[_tag].toml``, a user controller whose
    version or module source differs from its ``metadata[_tag].json`` gives an
    :class:`InputChangedWarning`. Any other file is not checked.

    Raises
    ------
    ConfigError
        A copy is missing or differs; the message names the file, the field and the
        manifest that records it.
    """
    scenario_file = Path(scenario_file)
    ref = scenario.tuner_path()
    if ref != "paper":
        copy = Path(ref)
        files = _read_manifest(copy.parent) if copy.parent.name == INPUTS_FOLDER else {}
        rec = files.get(copy.name)
        if isinstance(rec, dict):
            manifest = f"{INPUTS_FOLDER}/{MANIFEST}"
            try:
                digest = sha256_of(copy)
            except OSError:
                raise ConfigError(
                    f"{copy}: missing; {scenario_file} reads it (field 'controller.tuner') "
                    f"and {manifest} records its SHA-256: restore the copy of "
                    f"{rec.get('copied from', 'the original')}"
                ) from None
            if digest != rec.get("sha256"):
                raise ConfigError(
                    f"{copy}: changed since it was saved (SHA-256 {digest[:12]}..., "
                    f"{manifest} records {str(rec.get('sha256'))[:12]}...); {scenario_file} "
                    "(field 'controller.tuner') would not rerun the saved run: restore the "
                    "file, or rerun from a scenario of your own"
                )
    meta_path = _metadata_of(scenario_file)
    if meta_path is None or not meta_path.is_file():
        return
    try:
        inputs = json.loads(meta_path.read_text(encoding="utf-8")).get("inputs") or {}
    except (OSError, ValueError, AttributeError):
        return  # not a metadata file of ours: nothing recorded to check
    cls = inputs.get("controller.class") if isinstance(inputs, dict) else None
    if isinstance(cls, dict) and cls.get("class"):
        now = controller_record(str(cls["class"]))
        changed = [k for k in ("version", "sha256") if cls.get(k) != now.get(k)]
        if changed:
            warnings.warn(
                f"{scenario_file}: the controller {cls['class']} differs from the saved run's "
                f"({', '.join(f'{k} {cls.get(k)} -> {now.get(k)}' for k in changed)}); the "
                "rerun flies the code installed now",
                InputChangedWarning,
                stacklevel=2,
            )
