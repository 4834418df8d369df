"""Atomic writing: every file flexlink writes appears whole under its name, or not at all.

The one way the package's writers put a file on disk (``Response.save``,
``RobotResult.save``, ``export_html``, the CSV, JSON, ElastoDyn and plot
writers, the CLI's tables). The text or bytes go to a temporary file beside the
target (same folder, so same file system), which is flushed to disk and renamed
over the target when complete. An error, a full disk or Ctrl-C removes the
temporary file and leaves the previous file as it was (or none). A read-only
file is refused, as :func:`open` would refuse it, though the folder would let
it be replaced.

A failure raises :class:`WriteError`, an ``OSError`` whose ``filename`` is the
user's path, never the temporary one, and whose message says what to do.
The path itself is checked before any work by
:func:`flexlink._checks.output_file` (its folder must exist: it is never created).
"""

from __future__ import annotations

import contextlib
import errno as _errno
import os
import stat
import tempfile
from pathlib import Path

#: What to do about a failed write, by ``errno`` (the rest: "give another path").
FIXES = {
    _errno.ENOSPC: "free space on that disk or write elsewhere",
    _errno.EDQUOT: "your disk quota is used up: free space or write elsewhere",
    _errno.EACCES: "you may not write there: choose a folder you can write to",
    _errno.EPERM: "you may not write there: choose a folder you can write to",
    _errno.EROFS: "the file system is read-only: write elsewhere",
    _errno.ENOENT: "its folder is gone or takes no new files: give another path",
    _errno.ENOTDIR: "its folder is gone: create it, or give another path",
    _errno.EISDIR: "it is a directory: give a file name",
    _errno.ENAMETOOLONG: "give a shorter name",
}


class WriteError(OSError):
    """A file that could not be written: ``filename`` is the user's path.

    ``str()`` reads ``cannot write to '<path>': <the system's reason> (<the fix>)``;
    ``errno``, ``strerror`` and ``filename`` are those of an ``OSError``; ``fix``
    (default: by ``errno``, :data:`FIXES`) what to do.
    """

    fix: str | None = None

    def __str__(self) -> str:
        fix = self.fix or FIXES.get(self.errno, "give another path")
        return f"cannot write to {self.filename!r}: {self.strerror} ({fix})"


def write_error(err: OSError, path) -> WriteError:
    """``err`` (raised while writing ``path``) as a :class:`WriteError` naming ``path``."""
    if isinstance(err, WriteError):
        return err
    code = err.errno if err.errno is not None else _errno.EIO
    return WriteError(code, err.strerror or str(err), os.fspath(path))


def _target(path: Path) -> Path:
    """The file a write to ``path`` changes: a symbolic link's target (as ``open`` does)."""
    return Path(os.path.realpath(path)) if os.path.islink(path) else path


def _new_file_mode(target: Path) -> int:
    """The permissions the file would get from ``open``: the old file's, else 0o666 less umask.

    ``mkstemp`` makes its file 0o600; a result file must stay readable as before.
    """
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        pass
    mask = os.umask(0o022)  # the only way to read it is to set it: put it back at once
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def replacing(path, mode: str = "w", **open_options):
    """Open a temporary file to be renamed over ``path`` when the ``with`` block ends well.

    Parameters
    ----------
    path : str or Path
        The file to write, already checked (:func:`flexlink._checks.output_file`).
    mode : str
        ``"w"`` (text) or ``"wb"`` (bytes).
    **open_options
        ``encoding=``, ``newline=`` of :func:`open`.

    Yields
    ------
    file
        The open temporary file.

    Raises
    ------
    WriteError
        Any ``OSError`` of the writing, naming ``path``. On any exception
        (Ctrl-C included) the temporary file is removed and ``path`` is left
        as it was.

    Notes
    -----
    A device or a pipe (``/dev/stdout``) cannot be replaced: it is written
    directly, as :func:`open` would.
    """
    path = Path(os.fspath(path))
    if path.exists() and not path.is_file():  # a device or a pipe (links followed: /dev/stdout)
        try:
            with open(path, mode, **open_options) as fh:
                yield fh
        except OSError as err:
            raise write_error(err, path) from None
        return
    target = _target(path)
    if target.exists() and not os.access(target, os.W_OK):  # renaming over it would be allowed
        err = WriteError(_errno.EACCES, "the file is read-only", os.fspath(path))
        err.fix = "make it writable (chmod u+w) or give another path"
        raise err
    try:  # a short prefix: a name the system takes must not fail for the temporary suffix
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name[:64]}.", suffix=".tmp")
    except OSError as err:  # name the user's file, not the temporary one
        failed = write_error(err, path)
        if target is not path and err.errno == _errno.ENOENT:  # a link to nowhere
            failed.fix = (
                f"it is a symbolic link to {os.readlink(path)!r}, whose folder does not "
                "exist: remove the link or give another name"
            )
        raise failed from None
    try:
        with os.fdopen(fd, mode, **open_options) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _new_file_mode(target))
        os.replace(tmp, target)
    except BaseException as exc:  # Ctrl-C, a full disk: remove the partial file, keep the old one
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise write_error(exc, path) from None
        raise


def write_text(path, text: str, *, encoding: str | None = None, newline: str | None = None):
    """Write ``text`` to ``path`` atomically (:func:`replacing`); returns ``path`` as a Path."""
    with replacing(path, "w", encoding=encoding, newline=newline) as fh:
        fh.write(text)
    return Path(os.fspath(path))


def save_figure(fig, path, fmt: str, **options) -> None:
    """Save a matplotlib figure to ``path`` in format ``fmt`` atomically (:func:`replacing`);
    ``options`` go to ``fig.savefig`` (``dpi=``, ...)."""
    with replacing(path, "wb") as fh:
        fig.savefig(fh, format=fmt, **options)


__all__ = ["FIXES", "WriteError", "replacing", "save_figure", "write_error", "write_text"]
