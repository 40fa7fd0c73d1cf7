// Helpers shared by the C-simulation tests: render a built-in scene with edits to its JSON.
#pragma once

#include "host/render/render.h"
#include "host/scene/scene.h"

#include <functional>
#include <string>

namespace sss::test {

using SceneEdit = std::function<void(nlohmann::json&)>;

inline Scene edited_scene(const std::string& name, const SceneEdit& edit) {
  SceneSource source = read_scene_source(name);
  if (edit) edit(source.root);
  return parse_scene(source);
}

inline RenderedFrame render_scene(const Scene& scene, Mode mode) { return render_frame(prepare_frame(scene), mode); }

inline RenderedFrame render_builtin(const std::string& name, Mode mode, const SceneEdit& edit = {}) {
  return render_scene(edited_scene(name, edit), mode);
}

inline double image_sum(const Image& image) {
  double sum = 0.0;
  for (glm::vec3 v : image.pixels) sum += double(v.r) + v.g + v.b;
  return sum;
}

}  // namespace sss::test
