"""Output paths checked before any work starts: a folder that can be made and written, a file
that can be written. A command calls these first, so a bad ``-o`` costs one line and exit 2
(``InvalidInputError``), not a traceback after minutes of rendering or episodes.
"""

from __future__ import annotations

import os
from pathlib import Path

from semsafe.exceptions import InvalidInputError


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    path = path.absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _creatable_folder(folder: Path, flag: str, named: Path) -> None:
    """Raise unless ``folder`` is a writable folder or can be created as one; the error names
    ``named``, the path given to ``flag``."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        what = "is a file, not a folder" if base == named.absolute() else f"cannot be made: {base} is a file"
        raise InvalidInputError(f"{flag} {named}: {what}")
    if not os.access(base, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{flag} {named}: {base} is not writable")


def output_folder(path: str | os.PathLike, flag: str = "-o") -> Path:
    """``path`` as a folder to write into (made later, by the command), or InvalidInputError."""
    folder = Path(path)
    _creatable_folder(folder, flag, folder)
    return folder


def output_file(
    path: str | os.PathLike, flag: str, suffix: str | None = None, make_folder: bool = False
) -> Path:
    """``path`` as a file to write (with ``suffix``, e.g. ".npz", when given) in an existing
    folder, or in one the command makes (``make_folder``), or InvalidInputError."""
    file = Path(path)
    if suffix is not None and file.suffix != suffix:
        raise InvalidInputError(f"{flag} {file}: the file must end in {suffix}")
    if file.is_dir():
        raise InvalidInputError(f"{flag} {file}: is a folder, not a file")
    if make_folder:
        _creatable_folder(file.parent, flag, file)
    elif not file.parent.is_dir():
        raise InvalidInputError(f"{flag} {file}: the folder {file.parent} does not exist")
    if not os.access(file if file.exists() else file.parent, os.W_OK):
        raise InvalidInputError(f"{flag} {file}: not writable")
    return file
