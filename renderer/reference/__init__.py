"""The exact float64 reference renderer (numpy ray casting), independent of the GL path.

    from renderer.reference import render_reference
    ref = render_reference(scene)            # ReferenceImage: pixels, color, ids, depth, visibility, edges

It shares only the scene model with the GL path; see docs/accuracy.md
for what it computes and the decisions it makes.
"""
from .deadline import ReferenceTooCostly
from .render import ReferenceImage, ReferenceTimeout, render_reference

__all__ = ["ReferenceImage", "ReferenceTimeout", "ReferenceTooCostly", "render_reference"]
