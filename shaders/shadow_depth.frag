// Depth-only pass: the rasteriser writes depth; planar masks write 0 where covered. A caster whose
// texture cuts holes discards them first.
#include <planar_mask_pars_fragment>
#ifdef USE_ALPHA_CUTOFF
in vec2 v_uv;
#include <image_pars>
#include <alpha_pars_fragment>
#endif

void main() {
#ifdef USE_ALPHA_CUTOFF
    alpha_cutoff_test(v_uv);
#endif
#include <planar_mask_fragment>
}
