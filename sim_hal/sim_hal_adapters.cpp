// The adapters are header-only; this translation unit checks the header compiles on its own.
#include "sim_hal/sim_hal_adapters.hpp"
