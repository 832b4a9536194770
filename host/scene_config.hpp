#pragma once
// A scene file of flags (rod_mixer --scene): TOML whose top-level keys are
// the flags' names without the dashes, read by toml++ for CLI11 (its own
// reader takes "[a" or a bare word without a complaint): a syntax error is
// refused with its line, a [section] by its name.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cstdint>
#include <istream>
#include <iterator>
#include <string>
#include <vector>

#include "errors.hpp"

namespace mixstress {

namespace detail {
// A TOML value as a flag's text (where: the key, for the message).
inline std::string toml_value_text(const toml::node& v, const std::string& where) {
  if (v.is_boolean()) return *v.value<bool>() ? "true" : "false";
  if (v.is_integer()) return std::to_string(*v.value<std::int64_t>());
  if (v.is_floating_point()) return fmt::format("{}", *v.value<double>());
  if (v.is_string()) return *v.value<std::string>();
  throw InputError(fmt::format("{} must be a number, a string or true/false", where));
}
}  // namespace detail

class TomlFlagFile : public CLI::Config {
 public:
  std::string to_config(const CLI::App*, bool, bool, std::string) const override { return {}; }
  std::vector<CLI::ConfigItem> from_config(std::istream& in) const override {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    toml::table root;
    try {
      root = toml::parse(text);
    } catch (const toml::parse_error& e) {
      throw CLI::ConfigError(fmt::format("TOML syntax error at line {}: {}", e.source().begin.line, e.description()));
    }
    std::vector<CLI::ConfigItem> out;
    for (const auto& [key, v] : root) {
      CLI::ConfigItem item;
      item.name = std::string(key.str());
      if (v.is_table() || v.is_array_of_tables())
        throw CLI::ConfigError(
            fmt::format("[{}]: no sections here: the keys are the flags' names at the top level (see --help)", item.name));
      try {
        if (const toml::array* a = v.as_array())
          for (const toml::node& x : *a) item.inputs.push_back(detail::toml_value_text(x, "key " + item.name));
        else item.inputs.push_back(detail::toml_value_text(v, "key " + item.name));
      } catch (const InputError& e) {
        throw CLI::ConfigError(e.what());
      }
      out.push_back(item);
    }
    return out;
  }
};

}  // namespace mixstress
