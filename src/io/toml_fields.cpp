#include "io/toml_fields.hpp"

#include <sstream>

namespace vitruvian::io {

toml::table parse_toml(std::string_view text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << "not valid TOML at line " << e.source().begin.line << ": " << e.description();
    throw FileError(origin, s.str());
  }
}

double toml_number(const toml::node& node, const std::string& origin, const std::string& key) {
  if (!node.is_number()) throw FileError(origin, "key '" + key + "' must be a number");
  const auto v = node.value<double>();
  if (!v) throw FileError(origin, "key '" + key + "' is an integer a number cannot hold exactly");
  return *v;
}

void assign_toml(const toml::node& node, const TomlSlot& slot, const std::string& origin,
                 const std::string& key, long long int_limit) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (!node.is_boolean())
            throw FileError(origin, "key '" + key + "' must be true or false");
          *p = node.as_boolean()->get();
        } else if constexpr (std::is_same_v<T, int>) {
          if (!node.is_integer()) throw FileError(origin, "key '" + key + "' must be an integer");
          const auto v = node.as_integer()->get();
          if (v < -int_limit || v > int_limit)
            throw FileError(origin, "key '" + key + "' is out of range");
          *p = static_cast<int>(v);
        } else {
          *p = toml_number(node, origin, key);
        }
      },
      slot);
}

void throw_as_config_error(const OptionError& e, const std::string& origin) {
  const std::string what = e.what();
  throw FileError(origin, "key '" + e.option() + "' " + what.substr(what.find(": ") + 2));
}

}  // namespace vitruvian::io
