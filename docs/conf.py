"""Sphinx configuration of cablewec's documentation site.

Build it (offline; warnings are errors, as CI runs it)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The pages are the Markdown files of docs/ (read by myst-parser); the API reference
(docs/api.rst) is built from the docstrings by autodoc, autosummary and numpydoc.
"""

import os
import sys
from pathlib import Path

# The package documented is this checkout's (src/), installed or not.
sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "src")))

import cablewec  # noqa: E402

project = "cablewec"
author = "The cablewec developers"
copyright = "The cablewec developers (MIT licence)"
release = version = cablewec.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "_templates", "Thumbs.db", ".DS_Store"]

# -- API reference -----------------------------------------------------------------------------
autosummary_generate = True            # docs/api/generated/, one page per public name (gitignored)
autosummary_imported_members = False
autodoc_default_options = {"members": False}
autodoc_typehints = "none"             # the numpydoc "Parameters" sections give the types
autodoc_mock_imports: list[str] = []
numpydoc_show_class_members = False    # members are listed by the class templates instead
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# The summaries of autosummary's tables are each docstring's first sentence: "Eq. 7" and
# "paper Fig. 6" do not end one.
import sphinx.ext.autosummary  # noqa: E402

sphinx.ext.autosummary.WELL_KNOWN_ABBREVIATIONS += ("Eq.", "Eqs.", "Fig.", "Figs.")

# No network: no intersphinx inventories are fetched.
intersphinx_mapping: dict = {}

# -- Markdown pages ----------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3               # [text](page.md#a-heading) links resolve

# -- HTML --------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"cablewec {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "navbar_align": "left",
    "header_links_before_dropdown": 5,
    "footer_start": ["copyright"],
    "footer_end": [],
    "secondary_sidebar_items": ["page-toc"],
}
# The left sidebar lists a page's sub-pages: only the API reference has any. (Each page named:
# two wildcard patterns matching one page would be a warning.)
html_sidebars = {page.stem: [] for page in Path(__file__).parent.glob("*.md")}
html_show_sourcelink = False
