// The surface terms the paper adds to the subsurface term (Fig. 5): a Lambertian diffuse lobe
// and a Blinn-Phong specular lobe weighted by Schlick's Fresnel reflectance, from every light,
// with shadow rays.
#pragma once

#include "host/scene/ray_scene.h"
#include "host/scene/scene.h"

#include <vector>

namespace sss {

std::vector<glm::vec3> surface_radiance(const std::vector<PixelHit>& pixels, const Scene& scene, const RayScene& rays);

}  // namespace sss
