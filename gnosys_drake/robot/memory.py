"""The robot's learnt memory: maps, reward and experience fields, as plain numpy arrays.

One :class:`Memory` is shared by the mental and the physical diagrams: learning in the physical
world changes what the next imagination predicts. Each internal model keeps its learnt state as
a *section*: a flat dict of fixed-shape numpy arrays (e.g. ``spatial_map``, ``pushing_map``,
``push_reward``, ``experiences``), plus the parameters and seed it was learnt with.

On disk a memory is one ``memory.npz`` whose entry ``__header__`` is the JSON header (format
version, the code that learnt it (:mod:`gnosys_drake.provenance`), sections, parameters,
seeds, every array's dtype and shape, and a SHA-256 of the arrays), and a human-readable copy of
that header, ``memory.json``. The ``.npz`` is written to a temporary file and renamed over the
old one, so a save killed at any moment leaves the previous memory intact. Loading uses
``allow_pickle=False`` and checks the header: a wrong version, shape or checksum, a truncated or
foreign file, each gets one clear :class:`MemoryFileError`.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..provenance import code_provenance

FORMAT = "gnosys_drake.memory"
FORMAT_VERSION = 1
FILENAME = "memory.npz"
HEADER_COPY = "memory.json"


class MemoryFileError(ValueError):
    """A memory file that cannot be used; the message says which file and what is wrong."""


@dataclass
class Section:
    arrays: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    seed: int | None = None


class Memory:
    """Named sections of learnt arrays.

    ``code`` is the provenance of the code that learnt it: the running code's for a new
    memory, the header's for a loaded one (``None`` for a file written before headers had
    it)."""

    def __init__(self):
        self.sections: dict[str, Section] = {}
        self.code: dict | None = code_provenance()

    def stale_reason(self) -> str | None:
        """Why this memory may not be what the running code would learn, or None if it is.

        It still loads and plans (the layout is checked on load); plans may differ from a
        memory learnt by this code."""
        now = code_provenance()
        if self.code is None:
            return (
                "it was learnt by an older gnosys_drake that did not record its code "
                f"(this code's learning fingerprint is {now['learning']})"
            )
        if self.code.get("learning") != now["learning"]:
            return (
                f"it was learnt by other code (gnosys_drake {self.code.get('gnosys_drake')}, learning fingerprint "
                f"{self.code.get('learning')}; this is {now['gnosys_drake']}, {now['learning']})"
            )
        return None

    def put(self, name: str, arrays: dict, params: dict | None = None, seed: int | None = None) -> None:
        checked = {}
        for key, value in arrays.items():
            array = np.asarray(value)
            if array.dtype == object:
                raise TypeError(f"memory section {name!r}: array {key!r} has dtype object; store numbers only")
            checked[key] = array
        self.sections[name] = Section(checked, dict(params or {}), seed)

    def get(self, name: str) -> Section:
        try:
            return self.sections[name]
        except KeyError:
            have = ", ".join(sorted(self.sections)) or "none"
            raise KeyError(f"the memory has no section {name!r} (it has: {have}); run `gnosys-drake learn`") from None

    def __contains__(self, name: str) -> bool:
        return name in self.sections

    # -- disk ---------------------------------------------------------------------------------

    def header(self) -> dict:
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "code": self.code,
            "sections": {
                name: {
                    "params": s.params,
                    "seed": s.seed,
                    "arrays": {k: {"dtype": str(a.dtype), "shape": list(a.shape)} for k, a in s.arrays.items()},
                }
                for name, s in sorted(self.sections.items())
            },
            "sha256": _digest(self._flat()),
        }

    def _flat(self) -> dict:
        return {f"{name}/{key}": a for name, s in sorted(self.sections.items()) for key, a in sorted(s.arrays.items())}

    def save(self, folder: str | Path) -> Path:
        """Write atomically into ``folder`` (created if needed); returns the .npz path."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        header = self.header()
        payload = dict(self._flat())
        payload["__header__"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
        target = folder / FILENAME
        fd, tmp = tempfile.mkstemp(prefix=".memory-", suffix=".npz.tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, **payload)
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        _write_text_atomically(folder / HEADER_COPY, json.dumps(header, indent=2) + "\n")
        return target

    @classmethod
    def load(cls, folder: str | Path) -> "Memory":
        folder = Path(folder)
        path = folder / FILENAME if folder.is_dir() else folder
        if not path.exists():
            raise MemoryFileError(f"{path}: no memory here (run `gnosys-drake learn --out {folder}`)")
        try:
            with np.load(path, allow_pickle=False) as data:
                if "__header__" not in data.files:
                    raise MemoryFileError(f"{path}: not a gnosys_drake memory (no header)")
                header = json.loads(bytes(data["__header__"]).decode())
                arrays = {k: data[k] for k in data.files if k != "__header__"}
        except MemoryFileError:
            raise
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise MemoryFileError(
                f"{path}: corrupt or truncated memory file ({exc.__class__.__name__}: {exc})"
            ) from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise MemoryFileError(
                f"{path}: not a gnosys_drake memory (format "
                f"{header.get('format') if isinstance(header, dict) else '?'!r})"
            )
        if header.get("version") != FORMAT_VERSION:
            raise MemoryFileError(
                f"{path}: memory format version {header.get('version')!r}, this gnosys_drake reads version "
                f"{FORMAT_VERSION}; run `gnosys-drake learn` again"
            )
        memory = cls()
        code = header.get("code")
        memory.code = code if isinstance(code, dict) else None
        for name, info in header.get("sections", {}).items():
            section_arrays = {}
            for key, spec in info.get("arrays", {}).items():
                flat = f"{name}/{key}"
                if flat not in arrays:
                    raise MemoryFileError(f"{path}: section {name!r} lacks array {key!r}")
                a = arrays[flat]
                if list(a.shape) != spec["shape"] or str(a.dtype) != spec["dtype"]:
                    raise MemoryFileError(
                        f"{path}: {name}/{key} has shape {list(a.shape)} {a.dtype}, the header says {spec['shape']} "
                        f"{spec['dtype']}"
                    )
                section_arrays[key] = a
            memory.sections[name] = Section(section_arrays, info.get("params", {}), info.get("seed"))
        if _digest(memory._flat()) != header.get("sha256"):
            raise MemoryFileError(f"{path}: checksum mismatch (the arrays were changed or damaged)")
        return memory


def _digest(flat: dict) -> str:
    h = hashlib.sha256()
    for key in sorted(flat):
        a = np.ascontiguousarray(flat[key])
        h.update(key.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _write_text_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}-", suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(text)
    os.replace(tmp, path)
