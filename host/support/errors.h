// The two kinds of failure, told apart by the exit status (README, "sss commands"): the user's
// input is wrong (an option, a scene, mesh, profile or image file, an output folder: exit 2,
// like a usage error), or something inside failed (a tool of the flow, a library: exit 1).
#pragma once

#include <stdexcept>

namespace sss {

// Bad input or usage: the message names the input and the problem.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sss
