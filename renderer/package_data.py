"""Where the folders shipped beside the code are: `shaders/`, the playground's `static/`.

The source tree keeps them at the top level (the layout of the design). A
wheel installs each inside the package that reads it (pyproject's
`package-dir` maps `shaders/` to `renderer/shaders/` and `static/` to
`app/static/`), so an installed copy finds its files whatever the working
directory. A source checkout (an editable install, or `pythonpath = .`)
imports the packages from the tree, and the folder is the tree's own.
"""
from __future__ import annotations

import importlib.resources
from pathlib import Path


class PackageDataMissing(RuntimeError):
    """A folder the package needs is neither installed with it nor in its source checkout."""


def package_folder(package: str, name: str) -> Path:
    """The folder `name` that `package` ships: `<package>/<name>` installed, `<checkout>/<name>` in a tree."""
    root = Path(str(importlib.resources.files(package)))
    installed = root / name
    if installed.is_dir():
        return installed
    checkout = root.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / name).is_dir():
        return checkout / name
    raise PackageDataMissing(
        f"the {name}/ folder of {package!r} is missing: it is neither installed at {installed} nor in a "
        f"source checkout; reinstall shaded from its wheel or source tree")
