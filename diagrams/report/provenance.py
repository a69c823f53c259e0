"""What made a report: the commit, Drake's version, the date and the machine."""
from __future__ import annotations

import os
import platform
from pathlib import Path

import numpy as np


ROOT = Path(__file__).resolve().parents[2]    # the repository (docs/, reports/) when run from a checkout


def provenance() -> dict:
    """What made this report: git commit (with a flag for local changes outside reports/), Drake
    version, date (UTC) and machine."""
    import datetime
    import importlib.metadata
    import platform
    import subprocess

    def git(*args):
        try:
            p = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            return None
        return p.stdout.strip() if p.returncode == 0 else None

    commit = git("rev-parse", "--short", "HEAD") if (ROOT / "pyproject.toml").is_file() else None
    if commit is None:
        commit = "not a git checkout"
    elif git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)reports"):
        commit += " + local changes"
    try:
        drake = importlib.metadata.version("drake")
    except importlib.metadata.PackageNotFoundError:
        import pydrake
        drake = getattr(pydrake, "__version__", "unknown")
    m = machine()
    return {"commit": commit, "drake": drake,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": f"{m['cpu']}, {m['cores']} cores, {platform.system()} {platform.machine()}",
            "python": m["python"]}


def _provenance_line(p: dict) -> str:
    return (f"Provenance: commit `{p['commit']}`, Drake {p['drake']}, written {p['date']} on {p['machine']}, "
            f"Python {p['python']}.")


def machine() -> dict:
    """The machine a benchmark ran on: CPU, cores, platform, Python, Drake and numpy versions."""
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from importlib.metadata import version
    return {"cpu": cpu or platform.processor(), "cores": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "drake": version("drake"), "commit": _commit(),
            "numpy": np.__version__}


def _commit() -> str:
    """The git commit of the checkout (with "+ local changes" when dirty), or "not a git checkout"."""
    import subprocess
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "not a git checkout"
    return head + (" + local changes" if dirty else "")
