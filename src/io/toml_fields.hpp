// Reading TOML configuration files into option structs: the shared parts of
// every config parser (the tracker's, the localizer's). Errors name the file
// and the key as the user wrote them.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/error.hpp"

namespace vitruvian::io {

/// Where a config key's value goes.
using TomlSlot = std::variant<int*, double*, bool*>;

/// Parses TOML text; FileError(origin) "not valid TOML at line N: ..." otherwise.
toml::table parse_toml(std::string_view text, const std::string& origin);

/// A number node (integer or float) as a finite double; FileError(origin)
/// naming `key` when it is no number, not finite (inf, nan), or beyond
/// +-`limit` (a guard against values such as 1e308 that overflow later).
double toml_number(const toml::node& node, const std::string& origin, const std::string& key,
                   double limit = 1e12);

/// FileError(origin) "unknown key 'K' (did you mean 'N'?)" with the known key
/// nearest to `key` by edit distance.
[[noreturn]] void throw_unknown_key(const std::string& origin, const std::string& key,
                                    const std::vector<std::string>& known);

/// Stores a scalar node in its slot; FileError(origin) naming `key` when the
/// type is wrong (true/false, an integer, a number), an integer's magnitude
/// exceeds `int_limit`, or a number is not finite or beyond +-1e12
/// (toml_number).
void assign_toml(const toml::node& node, const TomlSlot& slot, const std::string& origin,
                 const std::string& key, long long int_limit = 1000000000);

/// An option struct's check() failure, reported with the file and the key:
/// "file 'F': key 'filter.particles' must be >= 2". The option names of
/// check() are the config keys.
[[noreturn]] void throw_as_config_error(const OptionError& e, const std::string& origin);

}  // namespace vitruvian::io
