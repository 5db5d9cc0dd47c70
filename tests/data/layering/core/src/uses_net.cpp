// A core file that reaches up into net: forbidden.
#include "panoview/net/endpoints.hpp"
#include "panoview/core/clock.hpp"
