// Depth-only pass: the rasteriser writes depth; planar masks write 0 where covered.
#include <planar_mask_pars_fragment>

void main() {
#include <planar_mask_fragment>
}
