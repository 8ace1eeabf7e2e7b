// Depth-only pass of the shadow buffers, and the planar projection of casters.
#include <shadow_caster_pars_vertex>

void main() {
#include <shadow_caster_vertex>
}
