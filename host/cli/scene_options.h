// The scene options every subcommand that renders shares (--scene, --mesh, --width, ...):
// they override fields of the scene's JSON before it is interpreted, so a scene from the command
// line is validated exactly like one from a file.
#pragma once

#include "host/cli/cli.h"
#include "host/render/render.h"
#include "host/scene/scene.h"

#include <string>
#include <vector>

namespace sss {

// `specs` followed by the shared scene options.
std::vector<OptionSpec> with_scene_options(std::vector<OptionSpec> specs);

Scene scene_from_options(const CommandLine& cli);

// Identifies a rendered result: the effective scene, the mode and, for fixed mode, the
// profile's text (for the --compare cache).
std::string scene_key(const Scene& scene, Mode mode, const Profile* profile = nullptr);

}  // namespace sss
