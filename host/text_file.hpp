#pragma once
// A small text output (CSV table) written whole or not at all: into
// PATH.part, then renamed over PATH, so an interrupted run leaves no
// half-written table.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "errors.hpp"

namespace mixstress {

inline void write_text_file(const std::string& path, const std::string& text) {
  const std::string part = path + ".part";
  {
    std::ofstream o(part, std::ios::binary | std::ios::trunc);
    o << text;
    o.close();
    if (!o) {
      std::remove(part.c_str());
      throw InputError("cannot write " + path + " (through " + part + ")");
    }
  }
  std::filesystem::rename(part, path);
}

}  // namespace mixstress
