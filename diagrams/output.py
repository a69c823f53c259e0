"""Where results go: only new places or our own earlier output are written, and always atomically.

The one door of every writer (report, studies, CLI): it imports nothing of heavyarm, so each can reach it.

Rules (issue 9):

- A report folder holds a marker file, ``.heavyarm-report`` (the heavyarm version).  An output folder may
  be new, or a folder with that marker; anything else (a file, a user's folder, a symbolic link) is refused
  with one line and left untouched.  A playback file may be new, or a file this module wrote (it carries
  ``HTML_MARKER`` in its head).
- The new output is written into a temporary sibling named ``.<name>.heavyarm-tmp-<pid>-<random>`` and
  moved into place: a folder by an atomic exchange of the two names (Linux ``renameat2``, macOS
  ``renamex_np``), a file by ``os.replace``, so the path always holds the old complete output or the new one.
  The temporary sibling is removed on any error and on Ctrl-C; one left by a killed process is removed by
  the next write into the same place (``.gitignore`` ignores the pattern).
- Folders and files get the user's umask (``tempfile.mkdtemp`` would give 0700).

``check_folder``/``check_file`` are cheap and run before any simulation, so a wrong ``--out`` costs a second.
"""
import ctypes
import os
import secrets
import shutil
import sys
import time
from contextlib import contextmanager
from pathlib import Path

MARKER = ".heavyarm-report"
TMP_TAG = ".heavyarm-tmp-"
HTML_MARKER = '<meta name="generator" content="heavyarm playback">'
TEST_HOOK = "HEAVYARM_TEST_HOOK"    # tests only: "crash" or "pause" just before the new output is moved in


class OutputError(Exception):
    """An output path that may not be written: the message is one line naming it."""


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("heavyarm")
    except Exception:   # noqa: BLE001 (an uninstalled tree still writes reports)
        return "unknown"


def _absolute(path) -> Path:
    path = Path(os.path.abspath(os.fspath(path)))
    if path.name in ("", ".", ".."):
        raise OutputError(f"{path}: not a usable output name")
    return path


def is_report(folder: Path) -> bool:
    """True for a folder that a heavyarm report writer made (it holds the marker file)."""
    folder = Path(folder)
    return folder.is_dir() and not folder.is_symlink() and (folder / MARKER).is_file()


def _is_own_file(path: Path) -> bool:
    """True when the file's head carries the generator mark, as written in a page or as a JSON string
    (``bench_md.write_benchmark``'s benchmark.json holds it as ``"generator": "<meta name=\\"...``)."""
    import json
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError:
        return False
    return HTML_MARKER.encode() in head or json.dumps(HTML_MARKER)[1:-1].encode() in head


def _check_parent(path: Path, make_parent: bool) -> None:
    """The parent exists and is writable (or, with ``make_parent``, its nearest existing ancestor is)."""
    parent = path.parent
    if make_parent:
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{path}: its parent folder {parent} does not exist" if not parent.exists()
                          else f"{path}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: the folder {parent} is not writable")


def check_folder(out, make_parent: bool = False) -> Path:
    """The absolute output folder if it may be written (new, or a heavyarm report), else OutputError.

    ``make_parent`` accepts a missing parent that can be created (the default ``reports/``; nothing is
    created here); otherwise the parent must exist.
    """
    out = _absolute(out)
    if out.is_symlink():
        raise OutputError(f"{out}: is a symbolic link; give the folder itself (nothing was written)")
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: exists and is a file, not a heavyarm report folder (nothing was written)")
    if out.is_dir() and not is_report(out):
        raise OutputError(f"{out}: exists and is not a heavyarm report (no {MARKER} in it); "
                          "nothing in it was touched: choose a new folder")
    _check_parent(out, make_parent)
    return out


def check_file(path) -> Path:
    """The absolute output file if it may be written (new, or a playback file we wrote), else OutputError."""
    path = _absolute(path)
    if path.is_symlink():
        raise OutputError(f"{path}: is a symbolic link; give the file itself (nothing was written)")
    if path.is_dir():
        raise OutputError(f"{path}: is a folder, not a file (nothing was written)")
    if path.exists() and not _is_own_file(path):
        raise OutputError(f"{path}: exists and was not written by heavyarm; it was not touched: choose a new name")
    _check_parent(path, False)
    return path


def _temp_name(target: Path) -> Path:
    return target.with_name(f".{target.name}{TMP_TAG}{os.getpid()}-{secrets.token_hex(4)}")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0
    return True


def stale_temporaries(target: Path) -> list[Path]:
    """The temporary siblings of ``target`` (our name pattern, not symbolic links) whose writing
    process no longer runs."""
    target = Path(target)
    prefix = f".{target.name}{TMP_TAG}"
    try:
        entries = list(target.parent.iterdir())
    except OSError:
        return []
    out = []
    for p in entries:
        pid_text = p.name[len(prefix):].split("-", 1)[0] if p.name.startswith(prefix) else ""
        if pid_text.isdigit() and not p.is_symlink() and not _alive(int(pid_text)):
            out.append(p)
    return out


def remove_stale(target: Path) -> list[Path]:
    """Removes temporaries of ``target`` left by processes that no longer run; returns what it removed.

    Only names of our pattern are considered, and of those only folders holding our marker (or empty)
    and files carrying our HTML marker (or empty): a look-alike that is not ours stays.
    """
    removed = []
    for p in stale_temporaries(_absolute(target)):
        try:
            if p.is_dir() and (is_report(p) or not any(p.iterdir())):
                shutil.rmtree(p)
                removed.append(p)
            elif p.is_file() and (p.stat().st_size == 0 or _is_own_file(p)):
                p.unlink()
                removed.append(p)
        except OSError:
            pass
    return removed


def _libc():
    try:
        return ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swaps two existing paths; False where the system cannot (then the caller falls back)."""
    libc = _libc()
    if libc is None:
        return False
    fa, fb = os.fsencode(a), os.fsencode(b)
    if hasattr(libc, "renameat2"):                       # Linux: renameat2(..., RENAME_EXCHANGE)
        rc = libc.renameat2(ctypes.c_int(-100), fa, ctypes.c_int(-100), fb, ctypes.c_uint(2))
    elif sys.platform == "darwin" and hasattr(libc, "renamex_np"):   # macOS: RENAME_SWAP
        rc = libc.renamex_np(fa, fb, ctypes.c_uint(2))
    else:
        return False
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):                              # EINVAL, ENOSYS, EOPNOTSUPP: not on this file system
        return False
    raise OSError(err, os.strerror(err), str(b))


def _test_hook() -> None:
    hook = os.environ.get(TEST_HOOK, "")
    if hook == "crash":
        raise RuntimeError(f"simulated crash before the output is moved in ({TEST_HOOK}=crash)")
    if hook == "pause":
        print(f"heavyarm: {TEST_HOOK}=pause: waiting before the output is moved in", file=sys.stderr, flush=True)
        time.sleep(60)


class Staging:
    """A temporary sibling of a report folder; ``commit`` swaps it into place, ``abort`` removes it."""

    def __init__(self, out, make_parent: bool = False):
        self.out = check_folder(out, make_parent)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        remove_stale(self.out)
        while True:
            self.path = _temp_name(self.out)
            try:
                os.mkdir(self.path)        # mode 0o777 less the umask, as for any folder the user makes
                break
            except FileExistsError:
                continue
        (self.path / MARKER).write_text(f"heavyarm report\nversion: {_version()}\n")

    def commit(self) -> Path:
        """Moves the new report into place (the old one, if any, is replaced at one instant)."""
        _test_hook()
        check_folder(self.out)           # still new or ours (it could have changed during the run)
        if self.out.exists():
            if _exchange(self.path, self.out):
                shutil.rmtree(self.path)   # now the old report
            else:                          # no atomic exchange here: a moment without the folder
                old = _temp_name(self.out)
                os.rename(self.out, old)
                os.rename(self.path, self.out)
                shutil.rmtree(old)
        else:
            os.rename(self.path, self.out)
        return self.out

    def abort(self) -> None:
        """Removes the temporary folder (after an error or Ctrl-C)."""
        if self.path.is_dir() and not self.path.is_symlink():
            shutil.rmtree(self.path, ignore_errors=True)


@contextmanager
def report_folder(out, make_parent: bool = False):
    """``with report_folder(out) as tmp:`` write into ``tmp``; on success it replaces ``out`` atomically."""
    staging = Staging(out, make_parent)
    try:
        yield staging.path
        staging.commit()
    except BaseException:
        staging.abort()
        raise


def mark_html(html: str) -> str:
    """``html`` with ``HTML_MARKER`` in its head, so a later write recognises the file as ours."""
    if HTML_MARKER in html[:4096]:
        return html
    i = html.find("<head>")
    if 0 <= i < 4000:
        return html[:i + 6] + HTML_MARKER + html[i + 6:]
    return f"<!-- heavyarm playback -->{HTML_MARKER}" + html


def write_file(path, data) -> Path:
    """Writes ``data`` (str or bytes) to ``path`` through a temporary sibling and ``os.replace``."""
    path = check_file(path)
    remove_stale(path)
    tmp = _temp_name(path)
    try:
        with open(tmp, "xb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
        check_file(path)
        os.replace(tmp, path)
    except BaseException:
        try:
            tmp.unlink()
        except FileNotFoundError:
            pass
        raise
    return path


def write_html(path, html: str) -> Path:
    """Writes a playback page (marked as ours) atomically to ``path``."""
    return write_file(path, mark_html(html))
