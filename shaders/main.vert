// Entry vertex shader of the main (forward) pass.
#include <common>
#include <lights_pars>
#include <material_pars>
#include <shadowmap_pars_vertex>
#include <lighting_pars>
#include <transform_pars_vertex>
#include <uv_pars_vertex>
#include <color_pars_vertex>
#include <image_pars>
#include <procedural_pars>
#include <bump_pars>
#include <bump_pars_vertex>
#include <gouraud_pars_vertex>

void main() {
#include <transform_vertex>
#include <shadowmap_vertex>
#include <uv_vertex>
#include <color_vertex>
#include <bump_vertex>
#include <gouraud_vertex>
}
