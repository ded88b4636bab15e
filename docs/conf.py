"""Sphinx configuration of pinadapt's documentation (MyST markdown pages, autodoc API).

Build it with warnings as errors (tests/test_docs.py does)::

    sphinx-build -W --keep-going -b html docs docs/_build/html
"""

from __future__ import annotations

import sys
from pathlib import Path

from sphinx.util.inspect import TypeAliasForwardRef

import pinadapt

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))  # pinadapt_docs

project = "pinadapt"
author = "pinadapt developers"
copyright = "pinadapt developers"
release = version = pinadapt.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "sphinx.ext.mathjax",
    "pinadapt_docs",  # the API pages from each package's __all__, the command-line reference
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
root_doc = "index"
toc_object_entries = False  # the API pages list hundreds of objects; the sidebar lists pages

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# Google-style docstrings; attributes as fields of the class, not as objects of their own
# (autodoc documents a dataclass's fields itself), typed by the docstring alone (the classes'
# annotations would make ambiguous references: two classes are called Sampling).
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True
napoleon_attr_annotations = False
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
# The array aliases by their names, not their expansions (``ndarray[tuple[Any, ...], ...]``).
autodoc_type_aliases = {"FloatArray": "FloatArray", "ArrayLike": "ArrayLike"}
# ... also inside a ``tuple[...]``, where Sphinx shows an alias by its repr.
TypeAliasForwardRef.__repr__ = lambda self: self.name  # type: ignore[method-assign]
autodoc_default_options = {"show-inheritance": True}

smartquotes = False  # "--flag" stays two dashes
# Unresolved references are not errors: type hints name NumPy, Pinocchio and typing objects,
# which have no pages here (no intersphinx: the build runs offline).
nitpicky = False

html_theme = "furo"
html_title = f"pinadapt {release}"
html_static_path: list[str] = []
