// Trees and JSON: the normalized configuration goes into manifests and the store as
// JSON, and a JSON document is one more source of a configuration tree. Not a plugin
// header (plugins see only config/tree.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include "framework/config/tree.hpp"

namespace poltrack {

// Typed scalars keep their type (text, number, integer, flag); a missing node is null.
nlohmann::json to_json(const Tree& t);
// Numbers, integers and flags become typed scalars; nodes carry no marks.
Tree tree_from_json(const nlohmann::json& j);

}  // namespace poltrack
