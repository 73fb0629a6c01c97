"""Shared by the getting-started examples: command line and figure plumbing."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def parser(doc: str, sweep: bool = False) -> argparse.ArgumentParser:
    """An argument parser with --out (and, for the sweep examples, --scheduler, --no-progress)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/examples"), help="output directory")
    if sweep:
        ap.add_argument("--scheduler", default=None,
                        help="tcp://host:port of a running Dask scheduler, or 'serial'; default: a LocalCluster")
        ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    return ap


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig: Any, path: Path) -> None:
    """Lay out, write and close a figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
