#pragma once
// The analysis reports bad input as the package's InputError (trajectory/, granular_trajectory/input_error.hpp):
// exit code 2 and one line naming the file.
#include "granular_trajectory/input_error.hpp"

namespace granular_analysis {

using granular::InputError;

}  // namespace granular_analysis
