// Errors that reach the user as a one-line reason and a non-zero exit.
#pragma once
#include <stdexcept>
#include <string>

namespace protogal {

/// Bad input: a parameter file, a snapshot or a command-line value the user must fix.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace protogal
