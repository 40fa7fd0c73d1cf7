// Built-in procedural shapes, so that the default scene needs no mesh file.
#pragma once

#include "host/scene/mesh.h"
#include "host/scene/scene.h"

namespace sss {

// "bulb": a surface of revolution about the x axis, length `size`, thick at one end (radius
//         0.23 size) and tapering to a thin tip: translucency shows at the tip, not the body.
// "sphere": radius `size`.
// "slab": a box size x size x thickness centred at the origin, thin along z.
// `resolution` sets the tessellation (segments around, rings along). Throws on an unknown type.
Mesh make_shape(const Shape& shape);

}  // namespace sss
