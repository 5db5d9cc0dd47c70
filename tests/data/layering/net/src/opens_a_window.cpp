// net opening a window: only renderer/gl may see GLFW.
#include <GLFW/glfw3.h>
#include <vector>
