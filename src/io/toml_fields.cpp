#include "io/toml_fields.hpp"

#include <cmath>
#include <sstream>

#include "core/nearest_name.hpp"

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

double toml_number(const toml::node& node, const std::string& origin, const std::string& key,
                   double limit) {
  double v = 0;
  if (const auto* i = node.as_integer())
    v = static_cast<double>(i->get());  // nearest double: integers beyond 2^53 round
  else if (const auto* f = node.as_floating_point())
    v = f->get();
  else
    throw FileError(origin, "key '" + key + "' must be a number");
  if (!std::isfinite(v)) throw FileError(origin, "key '" + key + "' must be a finite number");
  if (std::abs(v) > limit) {
    std::ostringstream s;
    s << "key '" << key << "' is out of range (magnitude above " << limit << ")";
    throw FileError(origin, s.str());
  }
  return v;
}

void throw_unknown_key(const std::string& origin, const std::string& key,
                       const std::vector<std::string>& known) {
  throw FileError(origin, "unknown key '" + key + "'" + did_you_mean(key, known));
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
            throw FileError(origin, "key '" + key + "' is out of range (magnitude above " +
                                        std::to_string(int_limit) + ")");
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
