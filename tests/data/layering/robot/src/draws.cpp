// robot and renderer know nothing of each other.
#include "panoview/renderer/panorama_renderer.hpp"
