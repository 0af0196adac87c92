// Reading TOML configuration files into option structs: the shared parts of
// every config parser (the tracker's, the localizer's). Errors name the file
// and the key as the user wrote them.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <variant>

#include "core/error.hpp"

namespace vitruvian::io {

/// Where a config key's value goes.
using TomlSlot = std::variant<int*, double*, bool*>;

/// Parses TOML text; FileError(origin) "not valid TOML at line N: ..." otherwise.
toml::table parse_toml(std::string_view text, const std::string& origin);

/// A number node as double; FileError(origin) naming `key` when it is no
/// number or an integer that a double cannot hold exactly (beyond 2^53).
double toml_number(const toml::node& node, const std::string& origin, const std::string& key);

/// Stores a scalar node in its slot; FileError(origin) naming `key` when the
/// type is wrong (true/false, an integer, a number) or an integer's magnitude
/// exceeds `int_limit`.
void assign_toml(const toml::node& node, const TomlSlot& slot, const std::string& origin,
                 const std::string& key, long long int_limit = 1000000000);

/// An option struct's check() failure, reported with the file and the key:
/// "file 'F': key 'filter.particles' must be >= 2". The option names of
/// check() are the config keys.
[[noreturn]] void throw_as_config_error(const OptionError& e, const std::string& origin);

}  // namespace vitruvian::io
