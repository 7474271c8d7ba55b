#pragma once
// The readers of the scenario file's sections (docs/simulate.md), which read_scenario calls in the
// file's order. Internal to wvs::io (not installed); tests/io/scenario_sections_test.cpp calls them.
// Each refuses a key it does not know and names the bad field by its dotted path in the file
// (camera.fx, perturbations[1].twist) with a wvs::InvalidInput; Scenario::validate checks the rest.

#include <yaml-cpp/yaml.h>

#include <vector>

#include "wvs/simulation/scenario.hpp"

namespace wvs::detail {

/// `camera:` (required): a width x height image and fx (required: no default camera), fy = fx,
/// skew = 0, (u0, v0) the image centre unless given.
/// @throws wvs::InvalidInput if width, height, fx or fy is not finite and > 0, or skew, u0 or v0 not finite.
Camera read_camera(const YAML::Node& node);

/// `object:`: its `points`, a list of [x, y, z] (metres, object frame), one column each.
/// @throws wvs::InvalidInput if points is missing, not a list, longer than ScenarioLimits::kMaxPoints,
///   or holds a point that is not three numbers.
Eigen::Matrix3Xd read_object_points(const YAML::Node& node);

/// `perturbations:`: a list of {start, duration (s), twist (m/s, rad/s), frame = camera, profile = bump}.
std::vector<Perturbation> read_perturbations(const YAML::Node& list);

/// `zoom:`: start (default 0 s), duration, final_focal_scale, principal_point_drift (default none).
ZoomProfile read_zoom(const YAML::Node& node);

/// `noise:`: sigma (pixels) and seed (default 1).
/// @throws wvs::InvalidInput if the seed is not a whole number in [0, 2^32 - 1].
ImageNoise read_noise(const YAML::Node& node);

/// `control:` into `s`: the gain (or an adaptive gain), control.hpp's options, the laws'; absent keys keep s's values
/// but interaction, gain_matrix and depth, which are then current, recomputed and true whatever `s` held.
void read_control(const YAML::Node& node, Scenario& s);

/// `laws:`: a list of law names, each kept once, at its first place.
std::vector<LawKind> read_laws(const YAML::Node& list);

/// `settling:`: position (m) and orientation (rad), each defaulting to SettlingThresholds'.
SettlingThresholds read_settling(const YAML::Node& node);

}  // namespace wvs::detail
