#include "granular_trajectory/h5md.hpp"
#include "granular_sim/system.hpp"
