#include "panoview/robot/scene.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <spdlog/spdlog.h>

#include <assimp/Importer.hpp>

#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"

namespace panoview::robot {

namespace fs = std::filesystem;

int Scene::add_texture(Image img) {
    textures.push_back(std::move(img));
    return int(textures.size()) - 1;
}

void Scene::add_quad(const Vec3& c, const Vec3& u, const Vec3& v, int texture, double ru, double rv) {
    SceneMesh m;
    m.texture = texture;
    const Vec3 p[4] = {c, c + u, c + u + v, c + v};
    const double t[4][2] = {{0, 0}, {ru, 0}, {ru, rv}, {0, rv}};
    for (int i = 0; i < 4; ++i)
        m.vertices.insert(m.vertices.end(), {float(p[i].x()), float(p[i].y()), float(p[i].z()), float(t[i][0]), float(t[i][1])});
    m.indices = {0, 1, 2, 0, 2, 3};
    meshes.push_back(std::move(m));
}

void Scene::add_box(const Vec3& c, const Vec3& s, int texture) {
    const Vec3 h = s / 2;
    const Vec3 X(s.x(), 0, 0), Y(0, s.y(), 0), Z(0, 0, s.z());
    // Faces seen from outside, texture upright (v down along -z) on the vertical faces.
    add_quad(c + Vec3(-h.x(), h.y(), h.z()), -Y, -Z, texture);    // front (-x face looks at the robot)
    add_quad(c + Vec3(h.x(), -h.y(), h.z()), Y, -Z, texture);     // back
    add_quad(c + Vec3(h.x(), h.y(), h.z()), -X, -Z, texture);     // left
    add_quad(c + Vec3(-h.x(), -h.y(), h.z()), X, -Z, texture);    // right
    add_quad(c + Vec3(-h.x(), h.y(), h.z()), X, -Y, texture);     // top
    add_quad(c + Vec3(-h.x(), -h.y(), -h.z()), X, Y, texture);    // bottom
}

fs::path default_photo_dir() { return "/usr/share/doc/opencv-doc/examples/data"; }

namespace {

Image stand_in(int index) {
    // A labelled checker so a missing photo is obvious, never a crash.
    Image img(256, 192, PixelFormat::Bgr8);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const bool on = ((x / 32) + (y / 32)) & 1;
            std::uint8_t* p = img.row(y) + 3 * x;
            p[0] = std::uint8_t(on ? 60 + 40 * (index % 4) : 220);
            p[1] = std::uint8_t(on ? 90 : 220 - 10 * (index % 5));
            p[2] = std::uint8_t(on ? 200 - 30 * (index % 3) : 220);
        }
    return img;
}

}  // namespace

Scene builtin_room(const fs::path& dir, int* found) {
    Scene s;
    s.description = "built-in room (photographs from " + dir.string() + ")";
    int n_found = 0;
    auto photo = [&](const char* name) {
        try {
            Image img = io::read_image(dir / name);
            ++n_found;
            return s.add_texture(std::move(img));
        } catch (const Error&) {
            return s.add_texture(stand_in(int(s.textures.size())));
        }
    };
    const double floor_z = -1.1, ceil_z = 1.9;
    // Walls: front at x = 4, back at x = -3, left at y = 3.5, right at y = -3.5; photos
    // hang as panels with gaps, on a neutral wall.
    Image wall_img(8, 8, PixelFormat::Bgr8);
    for (size_t i = 0; i < wall_img.pixels.size(); i += 3) {
        wall_img.pixels[i] = 180;
        wall_img.pixels[i + 1] = 190;
        wall_img.pixels[i + 2] = 196;
    }
    const int wall = s.add_texture(wall_img);
    const char* photos[] = {"building.jpg", "home.jpg", "leuvenA.jpg", "aero1.jpg", "baboon.jpg", "fruits.jpg",
                            "graf1.png",    "messi5.jpg", "HappyFish.jpg", "board.jpg", "box_in_scene.png", "orange.jpg",
                            "apple.jpg",    "butterfly.jpg", "blox.jpg", "pic1.png"};
    int next = 0;
    struct WallDef {
        Vec3 origin, along, down;
        double length;
    };
    const double H = ceil_z - floor_z;
    const WallDef walls[] = {
        {{4, 3.5, ceil_z}, {0, -1, 0}, {0, 0, -1}, 7},    // front, seen from the origin: left to right
        {{-3, -3.5, ceil_z}, {0, 1, 0}, {0, 0, -1}, 7},   // back
        {{-3, 3.5, ceil_z}, {1, 0, 0}, {0, 0, -1}, 7},    // left
        {{4, -3.5, ceil_z}, {-1, 0, 0}, {0, 0, -1}, 7},   // right
    };
    for (const WallDef& w : walls) {
        // Nudge the wall behind its photos so depth testing keeps them in front.
        const Vec3 normal_in = w.along.cross(w.down).normalized() * -1;
        s.add_quad(w.origin - 0.01 * normal_in, w.along * w.length, w.down * H, wall);
        for (double a = 0.25; a + 1.5 <= w.length; a += 1.75) {
            const int tex = photo(photos[next++ % 16]);
            const Image& t = s.textures[tex];
            const double pw = 1.5, ph = std::min(1.3, pw * t.height / t.width);
            s.add_quad(w.origin + w.along * a + w.down * (H / 2 - ph / 2 - 0.1), w.along * pw, w.down * ph, tex);
        }
    }
    // Floor: the calibration chessboard, tiled; ceiling: plain.
    const int floor_tex = photo("left01.jpg");
    s.add_quad({-3, 3.5, floor_z}, {7, 0, 0}, {0, -7, 0}, floor_tex, 4, 4);
    s.add_quad({4, 3.5, ceil_z}, {-7, 0, 0}, {0, -7, 0}, wall);
    // Objects at 0.3 to 4 m, for real disparity and parallax: the nearest where a hand
    // holds a tool, low in the view at rest (docs/depth.md).
    s.add_box({0.33, -0.07, -0.03}, {0.06, 0.06, 0.06}, photo("orange.jpg"));
    s.add_box({0.5, 0.12, -0.25}, {0.1, 0.1, 0.1}, photo("LinuxLogo.jpg"));
    s.add_box({1.0, -0.35, -0.35}, {0.25, 0.25, 0.25}, photo("chicky_512.png"));
    s.add_box({2.0, 0.7, -0.6}, {0.45, 0.45, 0.45}, photo("starry_night.jpg"));
    const int poster = photo("left02.jpg");
    s.add_quad({3.0, -0.6, 0.6}, {0, -1.2, 0}, {0, 0, -0.9}, poster);  // a chessboard poster at 3 m
    if (found) *found = n_found;
    if (n_found == 0)
        spdlog::warn("scene: no photographs found in {} (install Debian's opencv-doc); using stand-in textures",
                     dir.string());
    return s;
}

Scene load_scene(const fs::path& file, double scale) {
    const std::string where = "scene " + file.string();
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(where, "file does not exist");
    if (!(scale > 0 && std::isfinite(scale))) throw Error(where, "scale must be positive");
    Assimp::Importer importer;
    const aiScene* ai = importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                             aiProcess_PreTransformVertices | aiProcess_FlipUVs);
    if (!ai || (ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !ai->mRootNode)
        throw Error(where, std::string("cannot load: ") + importer.GetErrorString());
    Scene s;
    s.description = file.string();
    std::vector<int> material_texture(ai->mNumMaterials, -1);
    for (unsigned i = 0; i < ai->mNumMaterials; ++i) {
        aiString path;
        if (ai->mMaterials[i]->GetTexture(aiTextureType_DIFFUSE, 0, &path) == AI_SUCCESS && path.length > 0) {
            try {
                material_texture[i] = s.add_texture(io::read_image(file.parent_path() / path.C_Str()));
                continue;
            } catch (const Error& e) {
                spdlog::warn("{}: {} (using the material colour)", where, e.what());
            }
        }
        aiColor4D c(0.7f, 0.7f, 0.7f, 1.0f);
        ai->mMaterials[i]->Get(AI_MATKEY_COLOR_DIFFUSE, c);
        Image px(1, 1, PixelFormat::Bgr8);
        px.pixels = {std::uint8_t(std::clamp(c.b, 0.f, 1.f) * 255), std::uint8_t(std::clamp(c.g, 0.f, 1.f) * 255),
                     std::uint8_t(std::clamp(c.r, 0.f, 1.f) * 255)};
        material_texture[i] = s.add_texture(px);
    }
    for (unsigned mi = 0; mi < ai->mNumMeshes; ++mi) {
        const aiMesh* am = ai->mMeshes[mi];
        SceneMesh m;
        m.texture = material_texture.empty() ? s.add_texture(Image(1, 1, PixelFormat::Bgr8)) : material_texture[am->mMaterialIndex];
        for (unsigned v = 0; v < am->mNumVertices; ++v) {
            const aiVector3D& p = am->mVertices[v];
            const aiVector3D t = am->HasTextureCoords(0) ? am->mTextureCoords[0][v] : aiVector3D(0, 0, 0);
            // Y-up (glTF: +Z forward, +X left) -> REP-103 (x forward, y left, z up).
            m.vertices.insert(m.vertices.end(), {float(scale * p.z), float(scale * p.x), float(scale * p.y), t.x, t.y});
        }
        for (unsigned f = 0; f < am->mNumFaces; ++f)
            if (am->mFaces[f].mNumIndices == 3)
                m.indices.insert(m.indices.end(), {am->mFaces[f].mIndices[0], am->mFaces[f].mIndices[1], am->mFaces[f].mIndices[2]});
        if (!m.indices.empty()) s.meshes.push_back(std::move(m));
    }
    if (s.meshes.empty()) throw Error(where, "has no triangles");
    return s;
}

}  // namespace panoview::robot
