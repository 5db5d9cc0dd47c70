#pragma once
// The only include of GL and EGL in panoview (private to renderer/gl).
#include <epoxy/egl.h>
#include <epoxy/gl.h>
