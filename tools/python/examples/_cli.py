"""Shared by the getting-started examples: command line and figure plumbing."""
from __future__ import annotations

import argparse
import json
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


def write_csv(df: Any, path: Path) -> None:
    """A table as CSV, its units (``df.attrs["units"]``) beside it in ``<path>.meta.json``
    (the convention of roverfmu.sweep's CSV tables, read back by ``sweep.read_table``)."""
    df.to_csv(path, index=False)
    Path(str(path) + ".meta.json").write_text(json.dumps({"units": dict(df.attrs.get("units", {}))}, indent=1))


def with_units(df: Any) -> Any:
    """The table with its columns labelled ``name [unit]`` (for printing)."""
    units = df.attrs.get("units", {})
    return df.rename(columns={c: f"{c} [{units[c]}]" for c in df.columns if units.get(c)})
