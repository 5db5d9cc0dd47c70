#pragma once
// The shaders' binding points, from the one file both languages read
// (shaders/include/bindings.inc.glsl).
#include "bindings.inc.glsl"
