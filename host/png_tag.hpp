#pragma once
// Which PNGs are ours: every picture carries a tEXt chunk "Software" =
// "mixstress" (render/offscreen_window.cpp), so a PNG of the same name that
// someone else made is not replaced, and a pictures folder holding such
// PNGs is refused before any work is done.
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mixstress {

inline constexpr const char* kPngSoftwareKey = "Software";
inline constexpr const char* kPngSoftware = "mixstress";

// Whether the file at path starts with the PNG signature.
inline bool is_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  return in.read(sig, 8) && std::string(sig, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

// Whether path is a PNG with our Software chunk (read chunk by chunk up to
// the image data, where libpng writes the text given before it).
inline bool png_is_ours(const std::string& path) {
  if (!is_png(path)) return false;
  std::ifstream in(path, std::ios::binary);
  in.seekg(8);
  const std::string want = std::string(kPngSoftwareKey) + '\0' + kPngSoftware;
  for (int chunk = 0; chunk < 64; ++chunk) {
    std::array<unsigned char, 8> head{};
    if (!in.read(reinterpret_cast<char*>(head.data()), 8)) return false;
    const std::uint32_t length = std::uint32_t(head[0]) << 24 | std::uint32_t(head[1]) << 16 | std::uint32_t(head[2]) << 8 | head[3];
    const std::string type(reinterpret_cast<const char*>(head.data()) + 4, 4);
    if (type == "IDAT" || type == "IEND") return false;
    if (type == "tEXt" && length == want.size()) {
      std::string text(length, '\0');
      if (!in.read(text.data(), length)) return false;
      if (text == want) return true;
      in.seekg(4, std::ios::cur);  // the CRC
    } else {
      in.seekg(std::streamoff(length) + 4, std::ios::cur);
    }
  }
  return false;
}

// Why a file where a picture goes is not ours to replace ("" if there is
// none, or it is ours): the message of either check.
inline std::string picture_in_the_way(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || png_is_ours(path)) return {};
  return path + ": a file of that name that " + (is_png(path) ? "is a PNG not written by mixstress" : "is not a PNG") +
         " is in the way (it is not overwritten)";
}

// Whether a file name ends in .png, in any case (.PNG, .Png).
inline bool is_png_name(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".png";
}

// The files named *.png (any case) in dir (not below it) that are not ours, sorted.
inline std::vector<std::string> foreign_pngs(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (is_png_name(e.path()) && !picture_in_the_way(e.path().string()).empty()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace mixstress
