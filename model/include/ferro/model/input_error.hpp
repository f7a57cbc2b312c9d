#pragma once
// The exception policy (docs/architecture.md, "Errors"). InputError is bad input: a file, key,
// value or argument that the user gave and can correct; `ferro` prints its message and exits 2.
// Everything else is not the input's fault: a runtime fault (a device, a write, a solver)
// exits 1, and a std::logic_error (std::invalid_argument, std::out_of_range, ...) is a broken
// precondition inside Ferro, a bug, reported as an internal error and never as bad input.
// Code that checks what the user typed throws InputError (or ConfigError, which names the
// file and key); code that checks what its caller passed throws std::invalid_argument.

#include <stdexcept>

namespace ferro {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ferro
