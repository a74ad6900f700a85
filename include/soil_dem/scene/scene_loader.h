// Scene loading: YAML text -> validated SceneConfig. docs/scene-format.md is the user reference.
//
// Every problem is reported as a soil_dem::Error whose message names the source, the key path and
// the offending value, e.g.
//   scene.yaml: simulation.time_step.dt: value -1e-05 is out of range (0, inf)
//   scene.yaml: simulation.gravty: unknown key (allowed: gravity, time_step, ...)
//   scene.yaml: line 12, column 3: malformed YAML: <parser message>
#pragma once

#include <string>
#include <vector>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem::scene {

// Reads the file at `path` and parses it with parse_scene_text (the path is the source name).
// Throws soil_dem::Error if the file cannot be read or the scene is invalid.
SceneConfig load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});

// Parses and validates a scene. `source_name` prefixes every error message and is stored in
// SceneConfig::source. `overrides` are "key.path=value" strings (the CLI's --set), applied to the
// YAML tree in order before conversion: the value is parsed as YAML (so "[0,0,-1]" is a list),
// list items are addressed by index ("walls.1.motion.velocity=[0,0,-0.01]"), missing map keys
// are created, and an index past the end of a list is an error naming the override.
SceneConfig parse_scene_text(const std::string& yaml_text, const std::string& source_name,
                             const std::vector<std::string>& overrides = {});

}  // namespace soil_dem::scene
