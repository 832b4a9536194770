#pragma once
// Damaging a file on purpose: the bytes [at, at + n) inverted in place, as a
// bad disk or a careless edit would leave them.
#include <filesystem>
#include <fstream>
#include <string>

namespace mixstress::testing {

inline void flip_bytes(const std::filesystem::path& p, std::streamoff at, std::size_t n) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  std::string bytes(n, '\0');
  f.seekg(at);
  f.read(bytes.data(), std::streamsize(n));
  for (char& ch : bytes) ch = static_cast<char>(~ch);
  f.seekp(at);
  f.write(bytes.data(), std::streamsize(n));
}

// n bytes inverted in the middle of the file.
inline void flip_middle(const std::filesystem::path& p, std::size_t n) {
  flip_bytes(p, std::streamoff(std::filesystem::file_size(p) / 2), n);
}

}  // namespace mixstress::testing
