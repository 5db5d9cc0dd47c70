// Every binding point, named once for both languages: the shaders include this file and
// so does the C++ that binds (renderer/src/bindings.hpp, robot/sim), so no number is
// written twice. Only #define lines: both preprocessors read them.
#ifndef BINDINGS_INC_GLSL
#define BINDINGS_INC_GLSL

// Uniform blocks (each mirrored in C++: renderer/pass_params.hpp, robot/sim).
#define BINDING_SPLICE_BLOCK 0      // SpliceBlock: the splice pass
#define BINDING_EYE_PASS_BLOCK 1    // EyePassBlock: the stereo pass, one range per eye
#define BINDING_SCENE_VIEW_BLOCK 2  // SceneViewBlock: the simulator's scene
#define BINDING_HUD_BLOCK 3         // HudBlock: the status panel

// The splice pass (compute): the eye's atlas as images, the frame as a texture.
#define BINDING_SPLICE_ATLAS_COLOR 0  // image unit
#define BINDING_SPLICE_ATLAS_STAMP 1  // image unit
#define BINDING_SPLICE_FRAME 0        // texture unit
// ... with DEPTH (docs/depth.md): the atlas's inverse range as an image, the frame's
// range image as a texture.
#define BINDING_SPLICE_ATLAS_DEPTH 2  // image unit
#define BINDING_SPLICE_FRAME_DEPTH 1  // texture unit

// The stereo pass: texture units ...
#define BINDING_STEREO_ATLAS_COLOR 0
#define BINDING_STEREO_ATLAS_STAMP 1
#define BINDING_STEREO_NEWEST_FRAME 2
#define BINDING_STEREO_ATLAS_DEPTH 3  // with DEPTH: the atlas's inverse range, linear
// ... and the lens grid's storage buffers.
#define BINDING_GRID_VERTICES 2
#define BINDING_GRID_CELLS 3
#define BINDING_GRID_CAMERA 4
#define BINDING_GRID_DEPTH 5  // with DEPTH: each vertex's parallax polynomial

// The status panel's texture unit.
#define BINDING_HUD_TEXTURE 0

// The simulator: the scene's surface texture; the camera lens pass's pinhole image and
// its lookup table.
#define BINDING_SCENE_SURFACE 0
#define BINDING_CAMERA_LENS_PINHOLE 0
#define BINDING_CAMERA_LENS_LUT 1

#endif
