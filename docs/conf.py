"""Sphinx configuration of the indicial user guide.

Build with ``pip install '.[docs]' && sphinx-build -b html docs docs/_build/html``.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import indicial  # noqa: E402

project = "indicial"
author = "indicial developers"
release = version = indicial.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# ignore-module-all: a module's own names only (those it defines), so that a name a module
# re-exports in its __all__ (cases.bridges' readers, ...) is documented once, where it lives
autodoc_default_options = {"members": True, "undoc-members": False, "ignore-module-all": True}
autodoc_member_order = "bysource"
exclude_patterns = ["_build", "tutorials/*.py"]
html_theme = "alabaster"
html_static_path = []
