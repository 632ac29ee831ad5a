"""Task hierarchies: the ``Hierarchy`` API (levels, enable/disable), TOML I/O, bundled files."""

from taskqp.hierarchy.levels import Hierarchy
from taskqp.hierarchy.toml_io import bundled_hierarchies, load_hierarchy

__all__ = ["Hierarchy", "bundled_hierarchies", "load_hierarchy"]
