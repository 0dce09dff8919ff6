#include "granular_analysis/tier/scaling.hpp"
