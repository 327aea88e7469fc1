#include "framework/config/tree_json.hpp"

namespace poltrack {

nlohmann::json to_json(const Tree& t) {
  switch (t.kind()) {
    case Tree::Kind::missing:
    case Tree::Kind::null:
      return nullptr;
    case Tree::Kind::scalar:
      return std::visit([](const auto& x) { return nlohmann::json(x); }, t.scalar());
    case Tree::Kind::sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (std::size_t i = 0; i < t.size(); ++i) a.push_back(to_json(t[i]));
      return a;
    }
    case Tree::Kind::mapping: {
      nlohmann::json o = nlohmann::json::object();
      for (std::size_t i = 0; i < t.size(); ++i) o[t.key(i).text()] = to_json(t[i]);
      return o;
    }
  }
  return nullptr;
}

Tree tree_from_json(const nlohmann::json& j) {
  if (j.is_null()) return Tree::null();
  if (j.is_boolean()) return Tree::flag(j.get<bool>());
  if (j.is_number_integer()) return Tree::integer(j.get<std::int64_t>());
  if (j.is_number()) return Tree::number(j.get<double>());
  if (j.is_string()) return Tree::text(j.get<std::string>());
  if (j.is_array()) {
    Tree a = Tree::sequence();
    for (const auto& x : j) a.push_back(tree_from_json(x));
    return a;
  }
  Tree o = Tree::mapping();
  for (const auto& [k, v] : j.items()) o.add(k, tree_from_json(v));
  return o;
}

}  // namespace poltrack
