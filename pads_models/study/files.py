"""Reading the text files a study names (the study itself, its base, a TLE file): regular
files only, of a bounded size, UTF-8, each failure a one-line error naming the file."""

from __future__ import annotations

from pathlib import Path

from pads_models.errors import StudyError
from pads_models.study.builtin import missing_hint, shown

MAX_FILE_BYTES = 4 << 20  # a study file is text a person wrote


def read_text_file(path: Path, what: str = "study file", label: str | None = None) -> str:
    """Read a UTF-8 text file, turning every failure into a one-line StudyError naming it
    (as ``label``, if given: ``builtin:NAME``; else relative to the working folder when inside
    it).  A missing ``studies/...`` path names the built-in of that name."""
    file = shown(path) if label is None else label
    try:
        if path.exists() and not path.is_dir() and not path.is_file():
            raise StudyError(file, f"not a regular file, expected a {what}")
        if path.is_file() and path.stat().st_size > MAX_FILE_BYTES:
            raise StudyError(
                file,
                f"{path.stat().st_size >> 20} MiB, more than a {what} of "
                f"{MAX_FILE_BYTES >> 20} MiB can be",
            )
        data = path.read_bytes()
    except FileNotFoundError:
        raise StudyError(file, f"no such {what}{missing_hint(path)}") from None
    except IsADirectoryError:
        raise StudyError(file, f"is a directory, expected a {what}") from None
    except PermissionError:
        raise StudyError(file, "cannot read: permission denied") from None
    except OSError as exc:
        raise StudyError(file, f"cannot read: {exc.strerror or exc}") from None
    if b"\x00" in data:
        raise StudyError(file, f"binary content, expected a YAML {what}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StudyError(
            file, f"not UTF-8 text (byte {exc.start}), expected a YAML {what}"
        ) from None
    if not text.strip():
        raise StudyError(file, f"empty {what}")
    return text
