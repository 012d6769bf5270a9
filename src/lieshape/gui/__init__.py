"""``lieshape gui``: interactive deformation in the browser.

The logic is plain and tested without a browser: :mod:`.picking` (click ray -> element, rings of the dual graph),
:mod:`.session` (handle set with undo, motions, ``--handles`` JSON, deformers per handle set), :mod:`.extras`
(interpolation pairs and keyframe lists, duck-typed and marker-based transfer), :mod:`.exports` (default file names,
downloads, animations), :mod:`.dialogs` (the questions asked before something is replaced or dropped) and
:mod:`.worker` (latest-request background thread). :mod:`.app` wires them to a viser page; import it only when
serving (it imports viser).
"""

from .picking import grow_rings, pick_element, ray_hits, surface_of
from .session import DeformEngine, HandleSession, HandleSpec

__all__ = ["DeformEngine", "HandleSession", "HandleSpec", "grow_rings", "pick_element", "ray_hits", "surface_of"]
