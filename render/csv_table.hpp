#pragma once
// A CSV file's columns by header name, as text (the plots read the tables
// bench_mixer, the sweep and the study write); numbers() converts one.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host/errors.hpp"

namespace mixstress::render {

// A CSV file's columns by header name, as text; numbers() converts one.
struct CsvTable {
  std::string path;
  std::map<std::string, std::vector<std::string>> columns;
  bool has(const std::string& name) const { return columns.count(name) > 0; }
  std::vector<double> numbers(const std::string& name) const {
    std::vector<double> out;
    const auto& col = columns.at(name);
    for (std::size_t i = 0; i < col.size(); ++i) {
      if (col[i].empty()) {  // an empty field is a missing value
        out.push_back(std::nan(""));
        continue;
      }
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(col[i], &used);
      } catch (const std::exception&) {
      }
      if (used != col[i].size() || !std::isfinite(v))
        throw InputError(fmt::format("{}: row {}, column '{}': '{}' is not a finite number", path, i + 2, name, col[i]));
      out.push_back(v);
    }
    return out;
  }
};

// needed: the columns that must be there, as numbers (checked before any
// drawing); text: those that must be there as text.
inline CsvTable read_csv(const std::string& path, const std::vector<std::string>& needed, const std::vector<std::string>& text = {}) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open CSV file " + path);
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + " is empty");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
  const auto chomp = [](std::string& l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();  // Windows line ends
  };
  chomp(line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  }
  for (const auto* list : {&needed, &text})
    for (const auto& n : *list)
      if (std::find(names.begin(), names.end(), n) == names.end()) throw InputError(path + ": no column '" + n + "' in the header");
  CsvTable t{path, {}};
  while (std::getline(in, line)) {
    chomp(line);
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::size_t i = 0;
    for (std::string c; std::getline(ss, c, ',') && i < names.size(); ++i) t.columns[names[i]].push_back(c);
    for (; i < names.size(); ++i) t.columns[names[i]].push_back("");  // a short row: the rest missing
  }
  if (t.columns.empty()) throw InputError(path + " has a header but no rows");
  for (const auto& n : needed) t.numbers(n);  // a bad number is refused before any drawing
  return t;
}

}  // namespace mixstress::render
