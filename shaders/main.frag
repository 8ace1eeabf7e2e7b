// Entry fragment shader of the main (forward) pass.
#include <common>
#include <lights_pars>
#include <material_pars>
#include <shadowmap_pars_fragment>
#include <shadow_cube_atlas_pars_fragment>
#include <shadow_filter_pars_fragment>
#include <shadow_normal_offset_pars_fragment>
#include <shadowmap_visibility_pars_fragment>
#include <planar_shadow_pars_fragment>
#include <shadow_layer_pars_fragment>
#include <lighting_pars>
#include <varyings_pars_fragment>
#include <uv_pars_fragment>
#include <color_pars_fragment>
#include <image_pars>
#include <procedural_pars>
#include <texture_pars_fragment>
#include <emission_map_pars_fragment>
#include <alpha_pars_fragment>
#include <bump_pars>
#include <bump_pars_fragment>
#include <gouraud_pars_fragment>
#include <output_pars_fragment>

out vec4 frag_color;

void main() {
#ifdef USE_ALPHA_CUTOFF
    alpha_cutoff_test(v_uv);
#endif
#include <normal_fragment>
#include <bump_fragment>
#include <shadowmap_fragment>
#include <lights_fragment>
#include <texture_fragment>
#include <layer_fragment>
#include <output_fragment>
}
