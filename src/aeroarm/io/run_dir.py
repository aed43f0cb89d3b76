"""Output directories (a run's config.yaml, log.h5, metrics.json, figures/; reproduce's table; an export's CSVs),
written atomically: the new output is staged in a hidden sibling folder and swapped in by renames, so an earlier
output stays intact until the new one is complete, and nothing is left half-written when anything fails.

Every output holds a manifest, ``.aeroarm.json``: its kind (``run``, ``reproduce``, ``compare``, ``export``,
``campaign``), the entries aeroarm wrote at its top and every file below it. Only a folder whose manifest has the same
kind, and which holds nothing else at any depth (but other aeroarm outputs, such as an export inside a run), is ever
replaced, and only when it can be: its parent lets it be renamed and each of its folders lets its entries be deleted
(checked before any work). A campaign's folder is not staged but grown in place (:func:`open_output_directory`),
each file listed in its manifest before it is renamed into place; a file whose name starts with :data:`PARTIAL`
is one aeroarm was writing when it was stopped, never a user's.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import uuid
from collections.abc import Callable, Collection, Iterator
from contextlib import contextmanager
from pathlib import Path

from aeroarm import interrupts
from aeroarm.errors import InputError

MANIFEST = ".aeroarm.json"
KINDS = ("run", "reproduce", "compare", "export", "campaign")
PARTIAL = ".aeroarm-partial-"
"""Name prefix of a file being written (renamed to its own name when complete)."""


def _manifest(folder: Path) -> dict | None:
    try:
        manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not (isinstance(manifest, dict) and manifest.get("kind") in KINDS and isinstance(manifest.get("entries"), list)):
        return None
    return manifest


def _files(folder: Path) -> list[str]:
    """Every file below ``folder`` (but its manifest), as sorted relative POSIX paths."""
    return sorted(str(Path(root, name).relative_to(folder).as_posix()) for root, _, names in os.walk(folder)
                  for name in names if Path(root, name) != folder / MANIFEST)


def _foreign(folder: Path, files: set[str]) -> list[str]:
    """What below ``folder`` aeroarm did not write: files not in ``files`` and folders that hold none of them,
    leaving out nested aeroarm outputs (a folder with its own manifest, such as an export inside a run)."""
    folders = {str(parent.as_posix()) for name in files for parent in Path(name).parents} - {"."}
    foreign = []
    for root, dirs, names in os.walk(folder):
        here = Path(root).relative_to(folder)
        for name in list(dirs):
            path = (here / name).as_posix()
            if name.startswith(PARTIAL):  # an output aeroarm was writing or moving aside when it was stopped
                dirs.remove(name)
            elif _manifest(folder / path) is not None:
                dirs.remove(name)  # a nested aeroarm output: replaced with this one
            elif path not in folders:
                foreign.append(path + "/")
                dirs.remove(name)
        foreign += [(here / name).as_posix() for name in names if (here / name).as_posix() not in files
                    and not (here == Path(".") and name == MANIFEST) and not name.startswith(PARTIAL)]
    return sorted(foreign)


def _writable(folder: Path) -> bool:
    """Entries can be added to, renamed in and deleted from ``folder`` by this process."""
    return os.access(folder, os.W_OK | os.X_OK, effective_ids=os.access in os.supports_effective_ids)


def _not_replaceable(folder: Path) -> str | None:
    """Why the output ``folder`` could not be replaced (renamed aside, then deleted), or None."""
    if not _writable(folder.parent):
        return f"{folder.parent} is not writable, so the earlier output cannot be moved aside"
    for root, _, _ in os.walk(folder):
        if not _writable(Path(root)):
            return f"{root} is not writable, so the earlier output's files cannot be deleted"
    return None


def check_output_directory(out: Path, kind: str) -> Path:
    """``out`` resolved; an :class:`InputError` if writing there could destroy something not ours: the current
    directory or one of its parents, a file, a folder that is not an aeroarm output of this ``kind``, or one that
    holds entries aeroarm did not write."""
    try:
        resolved = out.resolve()
        here = Path.cwd().resolve()
        if resolved == here or resolved in here.parents:
            raise InputError(f"{out}: is the current directory or one of its parents; give a new folder",
                             option="--out")
        blocker = next((p for p in (resolved, *resolved.parents) if p.exists() and not p.is_dir()), None)
        if blocker == resolved:
            raise InputError(f"{out}: exists and is not a directory", option="--out")
        if blocker is not None:
            raise InputError(f"{out}: {blocker} is a file, not a folder", option="--out")
        entries = sorted(p.name for p in resolved.iterdir()) if resolved.is_dir() else []
    except OSError as exc:
        raise InputError(f"{out}: cannot be used ({exc.strerror or exc})", option="--out") from exc
    except RuntimeError as exc:  # a symlink loop
        raise InputError(f"{out}: cannot be resolved ({exc})", option="--out") from exc
    if not entries:
        return resolved
    manifest = _manifest(resolved)
    if manifest is None:
        raise InputError(f"{out}: exists and is not an aeroarm output (no {MANIFEST}); give a new or empty "
                         "folder", option="--out")
    if manifest["kind"] != kind:
        article = "an" if kind[0] in "aeiou" else "a"
        raise InputError(f"{out}: is an aeroarm {manifest['kind']} output, which {article} {kind} does not "
                         "replace", option="--out")
    if not isinstance(manifest.get("files"), list):
        raise InputError(f"{out}: was written by an earlier aeroarm whose {MANIFEST} does not list its files; "
                         "delete it or give a new folder", option="--out")
    foreign = _foreign(resolved, set(manifest["files"]))
    if foreign:
        raise InputError(f"{out}: holds entries aeroarm did not write ({', '.join(foreign[:3])}); move them "
                         "or give a new folder", option="--out")
    if kind != "campaign":  # a campaign's folder is resumed in place, never replaced
        why = _not_replaceable(resolved)
        if why is not None:
            raise InputError(f"{out}: an earlier output that cannot be replaced: {why}; give a new folder",
                             option="--out")
    return resolved


@contextmanager
def staged_directory(out: Path, kind: str) -> Iterator[Path]:
    """Yield a new hidden sibling of ``out`` to fill with an output of ``kind``. On success a manifest is added,
    the old ``out`` (if any) renamed aside, the staging folder renamed to ``out`` and the old one deleted, with
    Ctrl-C and SIGTERM ignored from the first rename on; on any error (Ctrl-C included) the staging folder, and any
    parent folder made for it, is deleted and ``out`` is untouched (put back if it was renamed aside). Checks ``out``
    first (:func:`check_output_directory`)
    and fails with an :class:`InputError` when its folder is not writable, before the caller does any work."""
    out = check_output_directory(out, kind)
    made = [p for p in (out.parent, *out.parent.parents) if not p.exists()]
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f"{PARTIAL}new-{out.name[:64]}-", dir=out.parent))
    except OSError as exc:
        _remove_empty(made)
        raise InputError(f"{out}: cannot write in {out.parent} ({exc.strerror or exc})", option="--out") from exc
    swapped = False
    try:
        yield staging
        (staging / MANIFEST).write_text(json.dumps({"kind": kind, "entries": sorted(os.listdir(staging)),
                                                    "files": _files(staging)}))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it private; the result is an ordinary folder
        with interrupts.held():
            old = out.with_name(f"{PARTIAL}old-{out.name[:64]}-{uuid.uuid4().hex[:8]}") if out.exists() else None
            if old is not None:
                os.replace(out, old)  # in the same folder: nothing to undo if it fails
            try:
                os.replace(staging, out)
            except OSError:
                if old is not None:
                    os.replace(old, out)  # the earlier output back in place
                raise
            swapped = True
            interrupts.commit()
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
                if old.exists():
                    print(f"aeroarm: warning: the previous output, moved to {old}, could not be deleted",
                          file=sys.stderr)
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
        if not swapped:
            _remove_empty(made)


@contextmanager
def grown_directory(out: Path, kind: str) -> Iterator[Path]:
    """``out`` as an output of ``kind`` grown in place (a campaign's, which the same command resumes): checked
    (:func:`check_output_directory`), made with its manifest when new. Each file written into it is listed with
    :func:`register_file` before it is renamed into place. However the block ends (an error, Ctrl-C, a command
    that stops early), a folder made here that holds none of aeroarm's files is removed again, with any parent
    folder made for it."""
    out = check_output_directory(out, kind)
    made = [p for p in (out, *out.parents) if not p.exists()]
    try:
        out.mkdir(parents=True, exist_ok=True)
        if _manifest(out) is None:
            _write_manifest(out, {"kind": kind, "entries": [], "files": []})
    except OSError as exc:
        _remove_empty(made)
        raise InputError(f"{out}: cannot write in {out.parent} ({exc.strerror or exc})", option="--out") from exc
    try:
        yield out
    finally:
        if made and not _files(out):
            (out / MANIFEST).unlink(missing_ok=True)
            _remove_empty(made)


def adopt_directory(out: Path, kind: str, entries: Collection[str]) -> bool:
    """Give ``out``, an output of ``kind`` that an earlier aeroarm wrote without a manifest, its manifest (every
    file below it listed) when it has none and holds nothing at its top but ``entries``; True when it did."""
    if not out.is_dir() or (out / MANIFEST).exists():
        return False
    top = os.listdir(out)
    if not top or not set(top) <= set(entries):
        return False
    _write_manifest(out, {"kind": kind, "entries": sorted(top), "files": _files(out)})
    return True


def _write_manifest(folder: Path, manifest: dict) -> None:
    """The manifest of ``folder``, written beside and renamed into place."""
    staging = folder / f"{PARTIAL}{MANIFEST}"
    staging.write_text(json.dumps(manifest))
    os.replace(staging, folder / MANIFEST)


def register_file(path: Path) -> None:
    """List ``path`` (a file written or about to be renamed into place, e.g. a run's video) in the manifest of the
    aeroarm output it sits in, if any, so that the output stays replaceable; the manifest is rewritten by a
    rename."""
    path = path.resolve()
    folder = next((p for p in path.parents if _manifest(p) is not None), None)
    if folder is None:
        return
    manifest = _manifest(folder)
    relative = path.relative_to(folder).as_posix()
    if not isinstance(manifest.get("files"), list) or relative in manifest["files"]:
        return
    manifest["files"] = sorted([*manifest["files"], relative])
    top = relative.split("/")[0]
    manifest["entries"] = sorted({*manifest["entries"], top})
    _write_manifest(folder, manifest)


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders (deepest first) that are still empty."""
    for folder in folders:
        try:
            folder.rmdir()
        except OSError:
            return


def check_output_file(out: Path, option: str, of_its_kind: Callable[[Path], bool],
                      marked: Callable[[Path], bool]) -> Path:
    """``out``, a single-file output (a video, a bench result), resolved; an :class:`InputError` naming ``option``
    unless it is a new path or an existing regular file ``of_its_kind`` that aeroarm wrote: listed in the manifest
    of the aeroarm output it sits in (:func:`register_file`) or ``marked`` as aeroarm's own. A folder, a symlink
    or any other file is refused, untouched."""
    try:
        if out.is_symlink():
            raise InputError(f"{option} {out}: is a symbolic link; give the file it points to or a new path")
        resolved = out.resolve()
        blocker = next((p for p in resolved.parents if p.exists() and not p.is_dir()), None)
        if blocker is not None:
            raise InputError(f"{option} {out}: {blocker} is a file, not a folder")
        if not resolved.exists():
            return resolved
        if not resolved.is_file():
            raise InputError(f"{option} {out}: exists and is not a file")
        folder = next((p for p in resolved.parents if _manifest(p) is not None), None)
        files = None if folder is None else _manifest(folder).get("files")
        listed = isinstance(files, list) and resolved.relative_to(folder).as_posix() in files
        if not (of_its_kind(resolved) and (listed or marked(resolved))):
            raise InputError(f"{option} {out}: exists and is not an aeroarm output of this kind; give a new path or "
                             "move it")
    except OSError as exc:
        raise InputError(f"{option} {out}: cannot be used ({exc.strerror or exc})") from exc
    except RuntimeError as exc:  # a symlink loop
        raise InputError(f"{option} {out}: cannot be resolved ({exc})") from exc
    return resolved


@contextmanager
def staged_file(out: Path, option: str, commit: bool = False) -> Iterator[Path]:
    """Yield a new hidden file beside ``out`` to write (its folder made if missing); on success it is renamed to
    ``out`` with Ctrl-C and SIGTERM ignored, and from then on with ``commit`` (the command's output is in place:
    :func:`aeroarm.interrupts.commit`); on any error (Ctrl-C included) it is deleted, with any folder made for
    it, and ``out`` is untouched. A folder that cannot be made or written in is an :class:`InputError` naming
    ``option``, before the caller does any work. Check ``out`` first with :func:`check_output_file`."""
    made = [p for p in (out.parent, *out.parent.parents) if not p.exists()]
    staging = out.with_name(f"{PARTIAL}{out.name[:64]}-{uuid.uuid4().hex[:8]}")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(staging, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    except OSError as exc:
        _remove_empty(made)
        raise InputError(f"{option} {out}: cannot write in {out.parent} ({exc.strerror or exc})") from exc
    replaced = False
    try:
        yield staging
        with interrupts.held():
            os.replace(staging, out)
            replaced = True
            if commit:
                interrupts.commit()
    finally:
        staging.unlink(missing_ok=True)
        if not replaced:
            _remove_empty(made)
