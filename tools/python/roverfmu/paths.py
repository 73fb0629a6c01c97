"""Where the product FMUs are."""
from __future__ import annotations

import os
from pathlib import Path


def _repo_root() -> Path | None:
    """The workspace root when this package is used from the source tree
    (tools/python/roverfmu), else the first parent of the working directory
    holding a Cargo.toml and a target/fmu directory."""
    here = Path(__file__).resolve().parents[3]
    if (here / "Cargo.toml").is_file():
        return here
    for d in [Path.cwd(), *Path.cwd().parents]:
        if (d / "Cargo.toml").is_file() and (d / "target" / "fmu").is_dir():
            return d
    return None


def fmu_dir() -> Path:
    """``$ROVERFMU_FMU_DIR``, else ``$CARGO_TARGET_DIR/fmu``, else ``<repo>/target/fmu``."""
    if os.environ.get("ROVERFMU_FMU_DIR"):
        return Path(os.environ["ROVERFMU_FMU_DIR"])
    if os.environ.get("CARGO_TARGET_DIR"):
        return Path(os.environ["CARGO_TARGET_DIR"]) / "fmu"
    root = _repo_root()
    if root is None:
        raise FileNotFoundError(
            "cannot find the product FMUs: set ROVERFMU_FMU_DIR (or CARGO_TARGET_DIR), or run from the "
            "rover-fmu workspace after `cargo run --release -p fmu-bundler -- --all`"
        )
    return root / "target" / "fmu"


def product_fmu(identifier: str) -> Path:
    """The built FMU of a model identifier, e.g. ``product_fmu("wheel_rig")``.

    Looked up in :func:`fmu_dir`; raises ``FileNotFoundError`` naming the
    directory, the FMUs it holds and how to build them.
    """
    d = fmu_dir()
    p = d / f"{identifier}.fmu"
    if not p.is_file():
        have = sorted(x.stem for x in d.glob("*.fmu")) if d.is_dir() else []
        raise FileNotFoundError(
            f"no FMU {identifier!r} in {d} (found: {', '.join(have) or 'none'}); build it with "
            f"`cargo run --release -p fmu-bundler -- {identifier}` or set ROVERFMU_FMU_DIR"
        )
    return p
