#pragma once
// A 3D scene for the simulated robot's cameras: textured triangle meshes in the world
// frame (REP-103, metres, the neck's rotation centre at the origin).
#include <filesystem>
#include <string>
#include <vector>

#include "panoview/core/image.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::robot {

struct SceneMesh {
    std::vector<float> vertices;  ///< x, y, z, u, v per vertex (v = 0 at the image's top row)
    std::vector<unsigned> indices;
    int texture = 0;
    static constexpr int kFloatsPerVertex = 5;
};

struct Scene {
    std::vector<SceneMesh> meshes;
    std::vector<Image> textures;  ///< Bgr8
    std::string description;

    int add_texture(Image img);
    /// A rectangle from `corner` spanning `u` (texture right) and `v` (texture down),
    /// its texture repeated (ru, rv) times.
    void add_quad(const Vec3& corner, const Vec3& u, const Vec3& v, int texture, double ru = 1, double rv = 1);
    /// An axis-aligned box, each face showing the whole texture.
    void add_box(const Vec3& centre, const Vec3& size, int texture);
};

/// The built-in room (docs/robot.md): walls of real photographs from Debian's opencv-doc
/// sample data (`photo_dir`), a tiled floor, and objects from 0.3 to 4 m. Where a photo is
/// missing a labelled procedural texture stands in and `photos_found` says how many were used.
Scene builtin_room(const std::filesystem::path& photo_dir, int* photos_found = nullptr);
std::filesystem::path default_photo_dir();

/// A user's scene from glTF 2.0 or OBJ through assimp; Y-up files are turned to Z-up
/// (glTF's +Z forward becomes +x). Throws panoview::Error naming the file.
Scene load_scene(const std::filesystem::path& file, double scale = 1.0);

}  // namespace panoview::robot
