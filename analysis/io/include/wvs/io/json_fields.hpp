#pragma once
/// @file json_fields.hpp
/// Typed reading of JSON fields that names the field in every error (wvs::InvalidInput).

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "wvs/camera.hpp"
#include "wvs/errors.hpp"

namespace wvs {

/// Rejects keys of `object` not in `allowed` (a typo must not be silently ignored).
void json_require_known_keys(const nlohmann::json& object, const std::string& path, const std::set<std::string>& allowed);
const nlohmann::json& json_require(const nlohmann::json& object, const std::string& path, const std::string& key);
/// A finite number.
double json_number(const nlohmann::json& value, const std::string& path);
/// A finite number, or `fallback` if the key is absent.
double json_number_or(const nlohmann::json& object, const std::string& path, const std::string& key, double fallback);
/// A finite number, or nullopt if the value is null.
std::optional<double> json_nullable_number(const nlohmann::json& value, const std::string& path);
bool json_boolean_or(const nlohmann::json& object, const std::string& path, const std::string& key, bool fallback);
std::string json_string_or(const nlohmann::json& object, const std::string& path, const std::string& key,
                      const std::string& fallback);
/// `value` as a message quotes it: a number by detail::to_text (as every message writes numbers),
/// anything else as JSON cut after 60 characters (detail::input_text), so that a message stays one short line.
std::string json_brief(const nlohmann::json& value);
/// {"K": [[fx, s, u0], [0, fy, v0], [0, 0, 1]], "width": W, "height": H}: bounds [0, W] x [0, H].
Camera json_camera(const nlohmann::json& value, const std::string& path);

}  // namespace wvs
