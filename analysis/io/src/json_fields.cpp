#include "wvs/io/json_fields.hpp"

#include <cmath>

#include "input_text.hpp"
#include "wvs/check.hpp"

namespace wvs {
namespace {

std::string type_of(const nlohmann::json& value) {
  if (value.is_number() && !std::isfinite(value.get<double>())) return "a non-finite number";
  return std::string(value.type_name()) + (value.is_primitive() && !value.is_null() ? " " + json_brief(value) : "");
}

std::string member(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

}  // namespace

std::string json_brief(const nlohmann::json& value) {
  // An integer is written as its digits (to_text would round beyond 2^53).
  if (value.is_number_float()) return detail::to_text(value.get<double>());
  return detail::input_text(value.dump());
}

void json_require_known_keys(const nlohmann::json& object, const std::string& path, const std::set<std::string>& allowed) {
  if (!object.is_object()) throw InvalidInput(path.empty() ? "request" : path, "an object", type_of(object));
  for (const auto& [key, value] : object.items()) {
    if (allowed.count(key) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InvalidInput(member(path, detail::input_text(key)), "one of the known keys (" + list + ")", "an unknown key");
    }
  }
}

const nlohmann::json& json_require(const nlohmann::json& object, const std::string& path, const std::string& key) {
  if (!object.is_object()) throw InvalidInput(path.empty() ? "request" : path, "an object", type_of(object));
  const auto it = object.find(key);
  if (it == object.end()) throw InvalidInput(member(path, key), "a value", "a missing field");
  return *it;
}

double json_number(const nlohmann::json& value, const std::string& path) {
  if (!value.is_number()) throw InvalidInput(path, "a number", type_of(value));
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InvalidInput(path, "a finite number", type_of(value));
  return x;
}

double json_number_or(const nlohmann::json& object, const std::string& path, const std::string& key, double fallback) {
  const auto it = object.find(key);
  return it == object.end() ? fallback : json_number(*it, member(path, key));
}

std::optional<double> json_nullable_number(const nlohmann::json& value, const std::string& path) {
  if (value.is_null()) return std::nullopt;
  return json_number(value, path);
}

bool json_boolean_or(const nlohmann::json& object, const std::string& path, const std::string& key, bool fallback) {
  const auto it = object.find(key);
  if (it == object.end()) return fallback;
  if (!it->is_boolean()) throw InvalidInput(member(path, key), "true or false", type_of(*it));
  return it->get<bool>();
}

std::string json_string_or(const nlohmann::json& object, const std::string& path, const std::string& key,
                      const std::string& fallback) {
  const auto it = object.find(key);
  if (it == object.end()) return fallback;
  if (!it->is_string()) throw InvalidInput(member(path, key), "a string", type_of(*it));
  return it->get<std::string>();
}

Camera json_camera(const nlohmann::json& value, const std::string& path) {
  json_require_known_keys(value, path, {"K", "width", "height"});
  const auto& K_json = json_require(value, path, "K");
  const std::string K_path = member(path, "K");
  if (!K_json.is_array() || K_json.size() != 3)
    throw InvalidInput(K_path, "a 3 x 3 array of rows", type_of(K_json));
  Eigen::Matrix3d K;
  for (int r = 0; r < 3; ++r) {
    const auto& row = K_json[static_cast<size_t>(r)];
    const std::string row_path = K_path + "[" + std::to_string(r) + "]";
    if (!row.is_array() || row.size() != 3) throw InvalidInput(row_path, "a row of 3 numbers", type_of(row));
    for (int c = 0; c < 3; ++c)
      K(r, c) = json_number(row[static_cast<size_t>(c)], row_path + "[" + std::to_string(c) + "]");
  }
  Camera camera;
  try {
    camera.intrinsics = Intrinsics::from_matrix(K);
  } catch (const InvalidInput& e) {
    throw InvalidInput(member(path, e.field()), "an upper-triangular invertible K", e.what());
  }
  const double width = json_number(json_require(value, path, "width"), member(path, "width"));
  const double height = json_number(json_require(value, path, "height"), member(path, "height"));
  if (!(width > 0.0)) throw InvalidInput(member(path, "width"), "a positive width in pixels", detail::to_text(width));
  if (!(height > 0.0)) throw InvalidInput(member(path, "height"), "a positive height in pixels", detail::to_text(height));
  camera.bounds = {0.0, width, 0.0, height};
  return camera;
}

}  // namespace wvs
