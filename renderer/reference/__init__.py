"""The exact float64 reference renderer (numpy ray casting), independent of the GL path.

    from renderer.reference import render_reference
    ref = render_reference(scene)            # ReferenceImage: pixels, color, ids, depth, visibility, edges

It shares only the scene model with the GL path; see docs/accuracy.md
for what it computes and the decisions it makes.
"""
from .deadline import ReferenceTooCostly
from .objects import CURVED, tessellation_matters
from .render import ReferenceImage, ReferenceTimeout, reference_pair, render_reference

__all__ = ["CURVED", "tessellation_matters", "ReferenceImage", "ReferenceTimeout", "ReferenceTooCostly", "reference_pair", "render_reference"]
