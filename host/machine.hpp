#pragma once
// What machine a figure was measured on (benchmark tables, run reports):
// the CPU model and the cores the process may use.
#include <omp.h>

#include <fstream>
#include <string>

namespace mixstress {

inline std::string machine_description() {
  std::string model = "unknown CPU";
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) {
      model = line.substr(line.find(':') + 1);
      model.erase(0, model.find_first_not_of(" \t"));
      break;
    }
  for (char& c : model)
    if (c == ',') c = ';';  // the description goes into CSV fields
  const int cores = omp_get_num_procs();
  return model + " (" + std::to_string(cores) + (cores == 1 ? " core)" : " cores)");
}

}  // namespace mixstress
