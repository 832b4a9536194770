#pragma once
#include <stdexcept>
#include <string>

namespace mixstress {

// Bad input from the user (flag, scene file, particle data): the message
// names the value and the limit it broke.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The run went wrong (particle left the domain, NaN, history overflow).
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace mixstress
