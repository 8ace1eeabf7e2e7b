"""Shadows in float64, by what each module holds; nothing here touches GL.

* `participants`: which lights cast, which objects receive (the shadow
  fields of `Features`), which objects each light's depth pass draws;
* `buffers`: each shadowed light's depth buffer fitted to its casters and
  receivers (`MapSetup`), the cube-face table of a point light's atlas and
  the bias;
* `planar`: the planar technique's receivers and projection.

The passes in `renderer.passes.shadow_pass` and `renderer.passes.planar_pass`
turn these numbers into draws; projection matrices come from
`renderer.projections`, as the camera's do.
"""
