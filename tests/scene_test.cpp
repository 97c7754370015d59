// Scene file parser: the DESIGN.md example parses to the right values, and each class of bad
// input is a voxel::Error whose message names the file and the key path.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "core/error.h"
#include "io/native_volume.h"
#include "io/scene.h"
#include "io/scene_world.h"

namespace voxel {
namespace {
namespace fs = std::filesystem;

const char* kDesignScene = R"({
    "world": {"size": [128, 128, 128], "generator": "empty"},
    "materials": [{"id": 1, "color": [0.8, 0.7, 0.5]}, {"id": 2, "color": [0.9, 0.9, 0.9], "reflect": 0.8}],
    "entities": [{"name": "crate", "shape": {"box": {"size": [8, 8, 8]}}, "material": 1,
                  "position": [64, 40, 64], "rotation": [1, 0, 0, 0], "velocity": [0, 0, 0],
                  "angular_velocity": [0, 0, 0], "dynamic": true}],
    "camera": {"position": [64, 90, -60], "look_at": [64, 30, 64], "fov_deg": 60},
    "sun": {"direction": [0.3, 1.0, 0.2], "shadows": true},
    "render": {"width": 320, "height": 240, "reflections": 1, "median_filter": false},
    "physics": {"gravity": [0, -9.81, 0], "dt": 0.016666667, "voxel_size_m": 0.1},
    "edits": [{"frame": 0, "op": "fill_box", "min": [0, 0, 0], "max": [128, 16, 128], "material": 1},
              {"frame": 30, "op": "carve_sphere", "center": [64, 16, 64], "radius": 10}]
})";

Scene parse(const std::string& text, const fs::path& baseDir = fs::current_path())
{
    return parseScene(text, baseDir, "scene.json");
}

// The message of the Error that parsing `text` throws ("" if none is thrown).
std::string errorOf(const std::string& text, const fs::path& baseDir = fs::current_path())
{
    try {
        parse(text, baseDir);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

#define EXPECT_SCENE_ERROR(text, expected)                                                          \
    do {                                                                                            \
        const std::string message = errorOf(text);                                                  \
        EXPECT_NE(message.find(expected), std::string::npos) << "input: " << (text) << "\nmessage: " << message; \
        EXPECT_EQ(message.rfind("scene.json: ", 0), 0u) << message;                                 \
    } while (0)

class TempFolder {
public:
    TempFolder() : path_(fs::temp_directory_path() / ("voxel_scene_test_" + std::to_string(::getpid())))
    {
        fs::remove_all(path_);
        fs::create_directories(path_ / "models");
    }
    ~TempFolder() { fs::remove_all(path_); }
    const fs::path& path() const { return path_; }
    void write(const fs::path& relative, const std::string& text) const { std::ofstream(path_ / relative) << text; }

private:
    fs::path path_;
};

TEST(SceneFile, DesignExampleParsesToItsValues)
{
    const Scene scene = parse(kDesignScene);
    EXPECT_EQ(scene.world.size, glm::ivec3(128, 128, 128));
    EXPECT_EQ(scene.world.generator, "empty");
    EXPECT_TRUE(scene.world.source.empty());

    ASSERT_EQ(scene.materials.size(), 2u);
    EXPECT_EQ(scene.materials[0].id, 1);
    EXPECT_FLOAT_EQ(scene.materials[0].material.color.g, 0.7f);
    EXPECT_EQ(scene.materials[1].id, 2);
    EXPECT_FLOAT_EQ(scene.materials[1].material.reflect, 0.8f);

    ASSERT_EQ(scene.entities.size(), 1u);
    const EntityDesc& crate = scene.entities[0];
    EXPECT_EQ(crate.name, "crate");
    EXPECT_EQ(crate.shape.kind, ShapeDesc::Kind::Box);
    EXPECT_EQ(crate.shape.size, glm::ivec3(8));
    EXPECT_EQ(crate.material, 1);
    EXPECT_EQ(crate.position, glm::vec3(64, 40, 64));
    EXPECT_FLOAT_EQ(crate.rotation.w, 1.0f);
    EXPECT_FLOAT_EQ(crate.rotation.x, 0.0f);
    EXPECT_TRUE(crate.dynamic);

    EXPECT_EQ(scene.camera.position, glm::vec3(64, 90, -60));
    EXPECT_EQ(scene.camera.lookAt, glm::vec3(64, 30, 64));
    EXPECT_FLOAT_EQ(scene.camera.fovDeg, 60.0f);

    EXPECT_NEAR(glm::length(scene.sun.direction), 1.0f, 1e-6f);
    EXPECT_NEAR(scene.sun.direction.y / scene.sun.direction.x, 1.0f / 0.3f, 1e-4f);
    EXPECT_TRUE(scene.sun.shadows);

    EXPECT_EQ(scene.render.width, 320);
    EXPECT_EQ(scene.render.height, 240);
    EXPECT_EQ(scene.render.reflections, 1);
    EXPECT_FALSE(scene.render.medianFilter);
    EXPECT_TRUE(scene.render.useOctree);

    EXPECT_FLOAT_EQ(scene.physics.gravity.y, -9.81f);
    EXPECT_FLOAT_EQ(scene.physics.dt, 0.016666667f);
    EXPECT_FLOAT_EQ(scene.physics.voxelSizeM, 0.1f);

    ASSERT_EQ(scene.edits.size(), 2u);
    EXPECT_EQ(scene.edits[0].frame, 0);
    EXPECT_TRUE(scene.edits[0].target.empty());
    EXPECT_EQ(scene.edits[0].command.op, EditOp::FillBox);
    EXPECT_EQ(scene.edits[0].command.min, glm::ivec3(0));
    EXPECT_EQ(scene.edits[0].command.max, glm::ivec3(128, 16, 128));
    EXPECT_EQ(scene.edits[0].command.material, 1);
    EXPECT_EQ(scene.edits[1].frame, 30);
    EXPECT_EQ(scene.edits[1].command.op, EditOp::CarveSphere);
    EXPECT_EQ(scene.edits[1].command.center, glm::vec3(64, 16, 64));
    EXPECT_FLOAT_EQ(scene.edits[1].command.radius, 10.0f);
}

TEST(SceneFile, EmptyObjectGivesDefaults)
{
    const Scene scene = parse("{}");
    const Scene defaults;
    EXPECT_EQ(scene.world.size, defaults.world.size);
    EXPECT_EQ(scene.world.generator, "empty");
    EXPECT_TRUE(scene.entities.empty());
    EXPECT_TRUE(scene.edits.empty());
    EXPECT_EQ(scene.render.width, defaults.render.width);
    EXPECT_EQ(scene.render.leafSize, 32);
    EXPECT_FLOAT_EQ(scene.physics.voxelSizeM, 0.1f);
}

TEST(SceneFile, AllEditOpsAndOptionalKeys)
{
    const Scene scene = parse(R"({
        "world": {"size": [64, 32, 48], "generator": "terrain", "seed": 4000000000, "material": 6},
        "entities": [{"name": "ball", "shape": {"sphere": {"radius": 5.5}}, "rotation": [0, 0, 2, 0], "dynamic": false},
                     {"shape": {"box": {"size": [2, 3, 4]}}}],
        "render": {"octree": false, "leaf_size": 32, "reflections": 8, "median_filter": true, "width": 16384, "height": 1},
        "edits": [{"op": "set", "at": [1, 2, 3], "material": 0, "frame": 5, "target": "ball"},
                  {"op": "fill_sphere", "center": [1.5, 2, 3], "radius": 0, "material": 255, "target": "world"},
                  {"op": "carve_box", "min": [-5, 0, 0], "max": [1, 2.0, 3]},
                  {"op": "fill_capsule", "from": [0, 0, 0], "to": [9, 9, 9], "radius": 2, "material": 3},
                  {"op": "carve_capsule", "from": [0, 0, 0], "to": [0, 0, 0], "radius": 1},
                  {"op": "paint", "center": [4, 4, 4], "radius": 3, "material": 4}]
    })");
    EXPECT_EQ(scene.world.generator, "terrain");
    EXPECT_EQ(scene.world.seed, 4000000000u);
    EXPECT_EQ(scene.world.material, 6);
    EXPECT_EQ(scene.entities[0].shape.kind, ShapeDesc::Kind::Sphere);
    EXPECT_FLOAT_EQ(scene.entities[0].shape.radius, 5.5f);
    EXPECT_FLOAT_EQ(scene.entities[0].rotation.y, 1.0f); // normalised from [0, 0, 2, 0]
    EXPECT_FLOAT_EQ(scene.entities[0].rotation.w, 0.0f);
    EXPECT_FALSE(scene.entities[0].dynamic);
    EXPECT_EQ(scene.entities[1].name, "entity1");
    EXPECT_FALSE(scene.render.useOctree);
    EXPECT_EQ(scene.render.leafSize, 32);
    EXPECT_TRUE(scene.render.medianFilter);
    ASSERT_EQ(scene.edits.size(), 6u);
    EXPECT_EQ(scene.edits[0].command.op, EditOp::SetVoxel);
    EXPECT_EQ(scene.edits[0].command.at, glm::ivec3(1, 2, 3));
    EXPECT_EQ(scene.edits[0].command.material, 0);
    EXPECT_EQ(scene.edits[0].target, "ball");
    EXPECT_EQ(scene.edits[0].frame, 5);
    EXPECT_TRUE(scene.edits[1].target.empty()); // "world" is the world
    EXPECT_EQ(scene.edits[2].command.max, glm::ivec3(1, 2, 3));
    EXPECT_EQ(scene.edits[3].command.op, EditOp::FillCapsule);
    EXPECT_EQ(scene.edits[3].command.to, glm::vec3(9));
    EXPECT_EQ(scene.edits[4].command.op, EditOp::CarveCapsule);
    EXPECT_EQ(scene.edits[5].command.op, EditOp::Paint);
    EXPECT_EQ(scene.edits[5].command.material, 4);
}

TEST(SceneFile, DefaultPaletteAndOverlay)
{
    const Palette defaults = Scene{}.palette();
    EXPECT_EQ(defaults.materials[1].color, glm::vec3(0.45f, 0.62f, 0.30f));
    EXPECT_EQ(defaults.materials[2].color, glm::vec3(0.6f, 0.6f, 0.62f));
    EXPECT_FLOAT_EQ(defaults.materials[3].reflect, 0.8f);
    EXPECT_EQ(defaults.materials[4].color, glm::vec3(0.8f, 0.15f, 0.12f));
    EXPECT_TRUE(defaults.materials[5].falling);
    EXPECT_FALSE(defaults.materials[6].falling);
    EXPECT_EQ(defaults.materials[6].color, glm::vec3(0.55f, 0.38f, 0.2f));
    // Hashed colours: deterministic, in range, not all alike.
    EXPECT_EQ(defaults.materials[17].color, Scene{}.palette().materials[17].color);
    EXPECT_NE(defaults.materials[17].color, defaults.materials[18].color);
    for (int id = 7; id < 256; ++id)
        for (int c = 0; c < 3; ++c) {
            EXPECT_GE(defaults.materials[size_t(id)].color[c], 0.0f);
            EXPECT_LE(defaults.materials[size_t(id)].color[c], 1.0f);
        }

    const Palette palette = parse(R"({"materials": [{"id": 3, "color": [0.1, 0.2, 0.3]}, {"id": 40, "falling": true, "reflect": 0.5}]})").palette();
    EXPECT_EQ(palette.materials[3].color, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_FLOAT_EQ(palette.materials[3].reflect, 0.8f); // keys left out keep the built-in value
    EXPECT_TRUE(palette.materials[40].falling);
    EXPECT_FLOAT_EQ(palette.materials[40].reflect, 0.5f);
    EXPECT_EQ(palette.materials[40].color, defaults.materials[40].color);
    EXPECT_EQ(palette.materials[1].color, defaults.materials[1].color);
}

TEST(SceneFile, WrongTypesNameTheKey)
{
    EXPECT_SCENE_ERROR(R"({"render": {"width": "320"}})", "scene.json: render.width: expected an integer");
    EXPECT_SCENE_ERROR(R"({"render": {"width": 2.5}})", "render.width: expected an integer");
    EXPECT_SCENE_ERROR(R"({"render": {"median_filter": "yes"}})", "render.median_filter: expected true or false");
    EXPECT_SCENE_ERROR(R"({"render": []})", "render: expected an object");
    EXPECT_SCENE_ERROR(R"({"entities": {}})", "entities: expected an array");
    EXPECT_SCENE_ERROR(R"({"materials": [5]})", "materials[0]: expected an object");
    EXPECT_SCENE_ERROR(R"({"camera": {"position": [1, 2]}})", "camera.position: expected an array of 3 numbers");
    EXPECT_SCENE_ERROR(R"({"camera": {"position": [1, "2", 3]}})", "camera.position: expected an array of 3 numbers");
    EXPECT_SCENE_ERROR(R"({"world": {"size": [1.5, 2, 3]}})", "world.size[0]: expected an integer");
    EXPECT_SCENE_ERROR(R"({"world": {"generator": 3}})", "world.generator: expected a string");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "a", "position": [0, 0, 0, 0]}]})",
                       "entities[0].position: expected an array of 3 numbers");
    EXPECT_SCENE_ERROR(R"({"entities": [{"rotation": [1, 0, 0]}]})", "entities[0].rotation: expected an array of 4 numbers");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "fill_box", "min": [0, 0, 0], "max": [1, 1, 1], "material": "stone"}]})",
                       "edits[0].material: expected an integer");
    EXPECT_SCENE_ERROR(R"([1, 2])", "expected a JSON object at the top level");
    EXPECT_SCENE_ERROR(R"({"render": {"width": 1e30}})", "render.width");
    EXPECT_SCENE_ERROR(R"({"render": {"width": 18446744073709551615}})", "render.width: must be between 1 and 16384");
}

TEST(SceneFile, UnknownKeysNameTheKey)
{
    EXPECT_SCENE_ERROR(R"({"bogus": 1})", "scene.json: bogus: unknown key");
    EXPECT_SCENE_ERROR(R"({"render": {"widht": 3}})", "render.widht: unknown key");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "a", "shape": {"box": {"size": [1, 1, 1], "colour": 1}}}]})",
                       "entities[0].shape.box.colour: unknown key");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"cone": {}}}]})", "entities[0].shape.cone: unknown shape");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"box": {"size": [1, 1, 1]}, "sphere": {"radius": 1}}}]})",
                       "entities[0].shape: expected an object with exactly one of");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "carve_box", "min": [0, 0, 0], "max": [1, 1, 1], "material": 1}]})",
                       "edits[0].material: not used by op \"carve_box\"");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "set", "at": [0, 0, 0], "material": 1, "colour": 1}]})",
                       "edits[0].colour: unknown key");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "explode"}]})", "edits[0].op: unknown op \"explode\"");
}

TEST(SceneFile, DuplicateKeysAreErrors)
{
    EXPECT_SCENE_ERROR(R"({"render": {"width": 3, "width": 4}})", "scene.json: render.width: duplicate key");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "a"}, {"name": "b", "name": "c"}]})", "entities[1].name: duplicate key");
    EXPECT_SCENE_ERROR(R"({"edits": [[1, 2], {"op": "set"}, {"op": "a", "op": "b"}]})", "edits[2].op: duplicate key");
    // The same key in sibling objects is fine.
    EXPECT_NO_THROW(parse(R"({"entities": [{"name": "a"}, {"name": "b"}], "camera": {"position": [0, 1, 0]}})"));
}

TEST(SceneFile, ImpossibleValuesNameTheKey)
{
    EXPECT_SCENE_ERROR(R"({"world": {"size": [0, 128, 128]}})", "world.size");
    EXPECT_SCENE_ERROR(R"({"world": {"size": [-4, 128, 128]}})", "world.size");
    EXPECT_SCENE_ERROR(R"({"world": {"size": [100000, 100000, 100000]}})", "world.size");
    EXPECT_SCENE_ERROR(R"({"world": {"size": [16384, 16384, 64]}})", "world.size");
    EXPECT_SCENE_ERROR(R"({"world": {"generator": "mountains"}})", "world.generator: unknown generator");
    EXPECT_SCENE_ERROR(R"({"world": {"generator": "file"}})", "world.source: required");
    EXPECT_SCENE_ERROR(R"({"world": {"grid": "density"}})", "world.grid: only used with world.source");
    EXPECT_SCENE_ERROR(R"({"world": {"seed": -1}})", "world.seed");
    EXPECT_SCENE_ERROR(R"({"world": {"material": 0}})", "world.material");
    EXPECT_SCENE_ERROR(R"({"camera": {"fov_deg": 180}})", "camera.fov_deg");
    EXPECT_SCENE_ERROR(R"({"camera": {"fov_deg": 0}})", "camera.fov_deg");
    EXPECT_SCENE_ERROR(R"({"camera": {"fov_deg": -30}})", "camera.fov_deg");
    EXPECT_SCENE_ERROR(R"({"camera": {"position": [1, 2, 3], "look_at": [1, 2, 3]}})", "camera.look_at: equals camera.position");
    EXPECT_SCENE_ERROR(R"({"camera": {"position": [1, 2, 3], "look_at": [1, -20, 3]}})", "camera.look_at: the view direction is vertical");
    EXPECT_SCENE_ERROR(R"({"materials": [{"id": 0}]})", "materials[0].id: must be between 1 and 255");
    EXPECT_SCENE_ERROR(R"({"materials": [{"id": 256}]})", "materials[0].id");
    EXPECT_SCENE_ERROR(R"({"materials": [{"color": [1, 1, 1]}]})", "materials[0].id: required key is missing");
    EXPECT_SCENE_ERROR(R"({"materials": [{"id": 7}, {"id": 7}]})", "materials[1].id: material 7 is already defined by materials[0]");
    EXPECT_SCENE_ERROR(R"({"materials": [{"id": 7, "color": [1.5, 0, 0]}]})", "materials[0].color");
    EXPECT_SCENE_ERROR(R"({"materials": [{"id": 7, "reflect": 2}]})", "materials[0].reflect");
    EXPECT_SCENE_ERROR(R"({"entities": [{"material": 0}]})", "entities[0].material");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "a"}, {"name": "a"}]})", "entities[1].name: duplicate entity name \"a\"");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": ""}]})", "entities[0].name");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "world"}]})", "entities[0].name");
    EXPECT_SCENE_ERROR(R"({"entities": [{"rotation": [0, 0, 0, 0]}]})", "entities[0].rotation: quaternion has zero length");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"sphere": {"radius": 0}}}]})", "entities[0].shape.sphere.radius");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"sphere": {"radius": 1e7}}}]})", "entities[0].shape.sphere.radius");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"sphere": {}}}]})", "entities[0].shape.sphere.radius: required key is missing");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"box": {"size": [8, 0, 8]}}}]})", "entities[0].shape.box.size");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"box": {"size": [16000, 16000, 16000]}}}]})", "entities[0].shape.box.size");
    EXPECT_SCENE_ERROR(R"({"entities": [{"shape": {"vdb": {"path": "no/such/file.vdb"}}}]})",
                       "entities[0].shape.vdb.path: file not found");
    EXPECT_SCENE_ERROR(R"({"sun": {"direction": [0, 0, 0]}})", "sun.direction: direction has zero length");
    EXPECT_SCENE_ERROR(R"({"render": {"width": 0}})", "render.width: must be between 1 and 16384");
    EXPECT_SCENE_ERROR(R"({"render": {"width": 16385}})", "render.width");
    EXPECT_SCENE_ERROR(R"({"render": {"height": 20000}})", "render.height");
    EXPECT_SCENE_ERROR(R"({"render": {"height": -1}})", "render.height");
    EXPECT_SCENE_ERROR(R"({"render": {"reflections": 9}})", "render.reflections: must be between 0 and 8");
    EXPECT_SCENE_ERROR(R"({"render": {"reflections": -1}})", "render.reflections");
    EXPECT_SCENE_ERROR(R"({"render": {"leaf_size": 12}})", "render.leaf_size: must be a power of two");
    EXPECT_SCENE_ERROR(R"({"render": {"leaf_size": 2}})", "render.leaf_size");
    EXPECT_SCENE_ERROR(R"({"render": {"leaf_size": 128}})", "render.leaf_size");
    EXPECT_SCENE_ERROR(R"({"physics": {"dt": 0}})", "physics.dt");
    EXPECT_SCENE_ERROR(R"({"physics": {"voxel_size_m": -0.1}})", "physics.voxel_size_m");
}

TEST(SceneFile, BadEditsNameTheKey)
{
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "fill_sphere", "center": [1, 2, 3], "material": 1}]})",
                       "edits[0].radius: required by op \"fill_sphere\"");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "set", "at": [1, 2, 3]}]})", "edits[0].material: required by op \"set\"");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "fill_capsule", "from": [0, 0, 0], "radius": 1, "material": 1}]})",
                       "edits[0].to: required");
    EXPECT_SCENE_ERROR(R"({"edits": [{"center": [1, 2, 3]}]})", "edits[0].op: required key is missing");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "fill_box", "min": [0, 0, 0], "max": [4, 4, 4], "material": 0}]})",
                       "edits[0].material: must be between 1 and 255");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "paint", "center": [0, 0, 0], "radius": 2, "material": 300}]})",
                       "edits[0].material");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "set", "at": [0, 0, 0], "material": 256}]})", "edits[0].material");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "carve_sphere", "center": [0, 0, 0], "radius": -1}]})",
                       "edits[0].radius: must not be negative");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "fill_box", "min": [0, 0, 0], "max": [4, 0, 4], "material": 1}]})",
                       "edits[0].max: must be greater than min");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "carve_box", "min": [0, 0, 0], "max": [4, 4, 4], "frame": -1}]})",
                       "edits[0].frame");
    EXPECT_SCENE_ERROR(R"({"entities": [{"name": "crate"}], "edits": [{"op": "carve_box", "min": [0, 0, 0], "max": [4, 4, 4], "target": "crat"}]})",
                       "edits[0].target: no entity named \"crat\"");
    EXPECT_SCENE_ERROR(R"({"edits": [{}, 3]})", "edits[0].op: required");
    EXPECT_SCENE_ERROR(R"({"edits": [{"op": "carve_box", "min": [0, 0, 0], "max": [4, 4, 4]}, 3]})", "edits[1]: expected an object");
}

TEST(SceneFile, InvalidJsonGivesLineAndColumn)
{
    const std::string message = errorOf("{\n  \"render\": {\n    \"width\": 320,\n  }\n}");
    EXPECT_NE(message.find("scene.json: invalid JSON"), std::string::npos) << message;
    EXPECT_NE(message.find("line 4"), std::string::npos) << message;
    EXPECT_NE(message.find("column"), std::string::npos) << message;
    EXPECT_EQ(message.find("[json.exception"), std::string::npos) << message;
    EXPECT_NE(errorOf("").find("scene.json: invalid JSON"), std::string::npos);
    EXPECT_NE(errorOf("{\"a\": 1").find("invalid JSON"), std::string::npos);
    EXPECT_NE(errorOf("{} trailing").find("invalid JSON"), std::string::npos);
    EXPECT_NE(errorOf("{\"render\": {\"width\": 1e400}}").find("scene.json"), std::string::npos);
}

TEST(SceneFile, PathsResolveAgainstTheSceneFolder)
{
    TempFolder folder;
    folder.write("models/rock.vdb", "not really a vdb");
    folder.write("models/world.vxl", "native");
    folder.write("scene.json", R"({
        "world": {"source": "models/world.vxl", "offset": [1, 2, 3], "size": [64, 64, 64]},
        "entities": [{"name": "rock", "shape": {"vdb": {"path": "models/rock.vdb", "grid": "ls"}}, "material": 2},
                     {"name": "copy", "shape": {"file": {"path": "./models/../models/world.vxl"}}}]
    })");
    const Scene scene = loadScene(folder.path() / "scene.json");
    EXPECT_EQ(scene.file, fs::absolute(folder.path() / "scene.json"));
    EXPECT_EQ(scene.world.generator, "file"); // a source implies the file generator
    EXPECT_EQ(scene.world.source, folder.path() / "models/world.vxl");
    EXPECT_EQ(scene.world.offset, glm::ivec3(1, 2, 3));
    EXPECT_EQ(scene.entities[0].shape.kind, ShapeDesc::Kind::Vdb);
    EXPECT_EQ(scene.entities[0].shape.path, folder.path() / "models/rock.vdb");
    EXPECT_EQ(scene.entities[0].shape.grid, "ls");
    EXPECT_EQ(scene.entities[1].shape.kind, ShapeDesc::Kind::File);
    EXPECT_EQ(scene.entities[1].shape.path, folder.path() / "models/world.vxl");

    // A source with a conflicting generator, or a path missing relative to the scene folder.
    EXPECT_NE(errorOf(R"({"world": {"source": "models/world.vxl", "generator": "terrain"}})", folder.path())
                  .find("scene.json: world.generator"), std::string::npos);
    EXPECT_NE(errorOf(R"({"world": {"source": "world.vxl"}})", folder.path()).find("world.source: file not found"),
              std::string::npos);
    EXPECT_NO_THROW(parse(R"({"world": {"source": "world.vxl", "generator": "file"}})", folder.path() / "models"));
    EXPECT_NE(errorOf(R"({"world": {"source": "models/world.vxl", "offset": [0, 2147483647, 0]}})", folder.path())
                  .find("scene.json: world.offset"), std::string::npos);
    EXPECT_NE(errorOf(R"({"world": {"offset": [0, 0, 0]}})", folder.path()).find("world.offset: only used with world.source"),
              std::string::npos);
}

TEST(SceneFile, LoadSceneErrorsNameTheFile)
{
    TempFolder folder;
    const fs::path missing = folder.path() / "missing.json";
    try {
        loadScene(missing);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    }
    EXPECT_THROW(loadScene(folder.path()), Error);
    folder.write("bad.json", R"({"render": {"width": true}})");
    try {
        loadScene(folder.path() / "bad.json");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), (folder.path() / "bad.json").string() +
                                             ": render.width: expected an integer, got a value of type boolean");
    }
}

} // namespace
} // namespace voxel

namespace voxel {
namespace {

// A world loaded from a file without a size takes the file's box (grown by a positive offset); an
// explicit size clips it, and the world keeps exactly the voxels that fall inside.
TEST(SceneWorld, SourceWithoutSizeTakesTheSourcesSize)
{
    TempFolder folder;
    VoxelVolume source({50, 20, 140});
    for (int z = 0; z < 140; ++z) source.set({z % 50, z % 20, z}, MaterialId(1 + z % 3));
    writeNativeVolume(folder.path() / "part.native", source);

    VoxelVolume whole = buildWorldVolume(parse(R"({"world": {"source": "part.native"}})", folder.path()));
    EXPECT_EQ(whole.size(), glm::ivec3(50, 20, 140));
    EXPECT_EQ(whole.data(), source.data());

    VoxelVolume shifted = buildWorldVolume(parse(R"({"world": {"source": "part.native", "offset": [3, 0, 5]}})", folder.path()));
    EXPECT_EQ(shifted.size(), glm::ivec3(53, 20, 145));
    EXPECT_EQ(shifted.at({3 + 7, 7, 5 + 7}), source.at({7, 7, 7}));
    EXPECT_EQ(shifted.solidCount(), source.solidCount());

    VoxelVolume clipped = buildWorldVolume(parse(R"({"world": {"source": "part.native", "size": [64, 64, 64]}})", folder.path()));
    EXPECT_EQ(clipped.size(), glm::ivec3(64));
    uint64_t inside = 0;
    for (int z = 0; z < 64; ++z) inside += source.at({z % 50, z % 20, z}) != kEmpty;
    EXPECT_EQ(clipped.solidCount(), inside);
}

} // namespace
} // namespace voxel

namespace voxel {
namespace {

TEST(SceneWorld, AGivenMaterialReplacesANativeSourcesMaterials)
{
    TempFolder folder;
    VoxelVolume source({4, 4, 4});
    source.set({1, 1, 1}, 7);
    source.set({2, 2, 2}, 9);
    writeNativeVolume(folder.path() / "part.native", source);
    VoxelVolume own = buildWorldVolume(parse(R"({"world": {"source": "part.native"}})", folder.path()));
    EXPECT_EQ(own.at({1, 1, 1}), 7);
    EXPECT_EQ(own.at({2, 2, 2}), 9);
    VoxelVolume replaced = buildWorldVolume(parse(R"({"world": {"source": "part.native", "material": 3}})", folder.path()));
    EXPECT_EQ(replaced.at({1, 1, 1}), 3);
    EXPECT_EQ(replaced.at({2, 2, 2}), 3);
    EXPECT_EQ(replaced.solidCount(), 2u);
}

} // namespace
} // namespace voxel
