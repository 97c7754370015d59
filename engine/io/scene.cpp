// Scene file parser (format: docs/scene-format.md). Strict by design: every key is known, every
// value type-checked and range-checked, and each error names the file and the key path, so a typo
// in a scene fails loudly instead of silently rendering something else.
#include "io/scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/log.h"

namespace voxel {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr size_t kMaxSceneBytes = size_t(64) << 20;
constexpr int kMaxImageEdge = 16384;
constexpr int kMaxReflections = 8;

std::string childPath(const std::string& parent, const std::string& key)
{
    return parent.empty() ? key : parent + "." + key;
}
std::string indexPath(const std::string& parent, size_t index) { return concat(parent, "[", index, "]"); }

// Colours of the built-in materials; other ids get a stable hashed colour so a scene that uses
// id 17 without defining it still renders distinguishably and identically everywhere.
Material defaultMaterial(int id)
{
    Material m;
    switch (id) {
    case 1: m.color = {0.45f, 0.62f, 0.30f}; break;                  // ground
    case 2: m.color = {0.60f, 0.60f, 0.62f}; break;                  // stone
    case 3: m.color = {0.85f, 0.85f, 0.90f}; m.reflect = 0.8f; break; // mirror
    case 4: m.color = {0.80f, 0.15f, 0.12f}; break;                  // red
    case 5: m.color = {0.86f, 0.78f, 0.50f}; m.falling = true; break; // sand
    case 6: m.color = {0.55f, 0.38f, 0.20f}; break;                  // wood
    default: {
        uint64_t h = uint64_t(id) * 0x9E3779B97F4A7C15ull;
        h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
        h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
        h ^= h >> 31;
        auto channel = [h](int shift) { return 0.25f + 0.65f * float((h >> shift) & 0xFF) / 255.0f; };
        m.color = {channel(0), channel(8), channel(16)};
    }
    }
    return m;
}

std::string describe(const json& value)
{
    if (value.is_number_float()) return concat("the number ", value.dump());
    if (value.is_number()) return concat("the integer ", value.dump());
    if (value.is_string()) {
        std::string text = value.get<std::string>();
        if (text.size() > 40) text = text.substr(0, 40) + "...";
        return concat("the string \"", text, "\"");
    }
    return concat("a value of type ", value.type_name());
}

// nlohmann::json keeps the last of repeated keys without a word; this parser callback rejects them,
// tracking the key path of the value being parsed.
class DuplicateKeyCheck {
public:
    explicit DuplicateKeyCheck(std::string displayName) : displayName_(std::move(displayName)) {}

    bool operator()(int /*depth*/, json::parse_event_t event, json& parsed)
    {
        switch (event) {
        case json::parse_event_t::object_start: frames_.push_back({false, 0, {}, {}}); break;
        case json::parse_event_t::array_start: frames_.push_back({true, 0, {}, {}}); break;
        case json::parse_event_t::key: {
            Frame& top = frames_.back();
            top.key = parsed.get<std::string>();
            if (!top.keys.insert(top.key).second)
                throw Error(concat(displayName_, ": ", path(), ": duplicate key"));
            break;
        }
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            frames_.pop_back();
            elementDone();
            break;
        case json::parse_event_t::value: elementDone(); break;
        }
        return true;
    }

private:
    struct Frame {
        bool isArray;
        size_t index;
        std::string key;
        std::set<std::string> keys;
    };

    void elementDone()
    {
        if (!frames_.empty() && frames_.back().isArray) ++frames_.back().index;
    }
    std::string path() const
    {
        std::string result;
        for (const Frame& frame : frames_) result = frame.isArray ? indexPath(result, frame.index) : childPath(result, frame.key);
        return result;
    }

    std::string displayName_;
    std::vector<Frame> frames_;
};

class SceneParser {
public:
    SceneParser(std::string displayName, fs::path baseDir)
        : displayName_(std::move(displayName)), baseDir_(std::move(baseDir))
    {
    }

    Scene parse(const json& root)
    {
        if (!root.is_object()) fail("", concat("expected a JSON object at the top level, got ", describe(root)));
        checkKeys(root, "", {"world", "materials", "entities", "camera", "sun", "render", "physics", "edits"});
        Scene scene;
        if (const json* v = member(root, "world")) scene.world = parseWorld(*v, "world");
        if (const json* v = member(root, "materials")) scene.materials = parseMaterials(*v, "materials");
        if (const json* v = member(root, "entities")) scene.entities = parseEntities(*v, "entities");
        if (const json* v = member(root, "camera")) scene.camera = parseCamera(*v, "camera");
        checkCamera(scene.camera);
        if (const json* v = member(root, "sun")) scene.sun = parseSun(*v, "sun");
        if (const json* v = member(root, "render")) scene.render = parseRender(*v, "render");
        if (const json* v = member(root, "physics")) scene.physics = parsePhysics(*v, "physics");
        if (const json* v = member(root, "edits")) scene.edits = parseEdits(*v, "edits", scene.entities);
        return scene;
    }

private:
    // ---- errors and generic values ----

    [[noreturn]] void fail(const std::string& path, const std::string& message) const
    {
        throw Error(path.empty() ? concat(displayName_, ": ", message) : concat(displayName_, ": ", path, ": ", message));
    }
    std::string what(const std::string& path) const { return concat(displayName_, ": ", path); }

    static const json* member(const json& object, const char* key)
    {
        auto it = object.find(key);
        return it == object.end() ? nullptr : &*it;
    }

    const json& requireMember(const json& object, const std::string& path, const char* key) const
    {
        const json* value = member(object, key);
        if (!value) fail(childPath(path, key), "required key is missing");
        return *value;
    }

    void expectObject(const json& value, const std::string& path) const
    {
        if (!value.is_object()) fail(path, concat("expected an object, got ", describe(value)));
    }

    void checkKeys(const json& object, const std::string& path, std::initializer_list<const char*> allowed) const
    {
        expectObject(object, path);
        for (auto it = object.begin(); it != object.end(); ++it) {
            bool known = false;
            for (const char* key : allowed) known = known || it.key() == key;
            if (known) continue;
            std::string list;
            for (const char* key : allowed) list += (list.empty() ? "" : ", ") + std::string(key);
            fail(childPath(path, it.key()), concat("unknown key (expected one of: ", list, ")"));
        }
    }

    int64_t integer(const json& value, const std::string& path, int64_t min, int64_t max) const
    {
        int64_t result = 0;
        if (value.is_number_unsigned()) {
            const uint64_t u = value.get<uint64_t>();
            if (u > uint64_t(max)) fail(path, concat("must be between ", min, " and ", max, ", got ", u));
            result = int64_t(u);
        } else if (value.is_number_integer()) {
            result = value.get<int64_t>();
        } else if (value.is_number_float()) {
            // 2.0 is accepted as 2: JSON writers differ in whether they print integral floats so.
            const double d = value.get<double>();
            if (!(std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15))
                fail(path, concat("expected an integer, got ", describe(value)));
            result = int64_t(d);
        } else {
            fail(path, concat("expected an integer, got ", describe(value)));
        }
        if (result < min || result > max) fail(path, concat("must be between ", min, " and ", max, ", got ", result));
        return result;
    }

    int intValue(const json& value, const std::string& path, int min = std::numeric_limits<int>::min(),
                 int max = std::numeric_limits<int>::max()) const
    {
        return int(integer(value, path, min, max));
    }

    double number(const json& value, const std::string& path) const
    {
        if (!value.is_number()) fail(path, concat("expected a number, got ", describe(value)));
        const double d = value.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > double(std::numeric_limits<float>::max()))
            fail(path, "number out of range");
        return d;
    }

    float floatValue(const json& value, const std::string& path) const { return float(number(value, path)); }

    float floatInRange(const json& value, const std::string& path, double min, double max) const
    {
        const double d = number(value, path);
        if (d < min || d > max) fail(path, concat("must be between ", min, " and ", max, ", got ", d));
        return float(d);
    }

    bool boolean(const json& value, const std::string& path) const
    {
        if (!value.is_boolean()) fail(path, concat("expected true or false, got ", describe(value)));
        return value.get<bool>();
    }

    std::string string(const json& value, const std::string& path) const
    {
        if (!value.is_string()) fail(path, concat("expected a string, got ", describe(value)));
        return value.get<std::string>();
    }

    const json& array(const json& value, const std::string& path) const
    {
        if (!value.is_array()) fail(path, concat("expected an array, got ", describe(value)));
        return value;
    }

    glm::vec3 vec3(const json& value, const std::string& path) const
    {
        if (!value.is_array() || value.size() != 3) fail(path, "expected an array of 3 numbers");
        glm::vec3 result;
        for (int i = 0; i < 3; ++i) {
            if (!value[size_t(i)].is_number()) fail(path, "expected an array of 3 numbers");
            result[i] = floatValue(value[size_t(i)], indexPath(path, size_t(i)));
        }
        return result;
    }

    glm::ivec3 ivec3(const json& value, const std::string& path) const
    {
        if (!value.is_array() || value.size() != 3) fail(path, "expected an array of 3 integers");
        glm::ivec3 result;
        for (int i = 0; i < 3; ++i) {
            if (!value[size_t(i)].is_number()) fail(path, "expected an array of 3 integers");
            result[i] = intValue(value[size_t(i)], indexPath(path, size_t(i)));
        }
        return result;
    }

    MaterialId materialId(const json& value, const std::string& path, int min = 1) const
    {
        return MaterialId(intValue(value, path, min, 255));
    }

    fs::path filePath(const json& value, const std::string& path) const
    {
        const std::string text = string(value, path);
        if (text.empty()) fail(path, "expected a file path, got an empty string");
        fs::path file(text);
        if (file.is_relative()) file = baseDir_ / file;
        std::error_code ec;
        fs::path absolute = fs::absolute(file, ec);
        if (ec) fail(path, concat("cannot resolve path \"", text, "\": ", ec.message()));
        absolute = absolute.lexically_normal();
        if (!fs::is_regular_file(absolute, ec)) fail(path, concat("file not found: ", absolute.string()));
        return absolute;
    }

    void checkSize(glm::ivec3 size, const std::string& path) const
    {
        checkVolumeSize(size, what(path).c_str());
    }

    // ---- sections ----

    WorldDesc parseWorld(const json& value, const std::string& path) const
    {
        checkKeys(value, path, {"size", "generator", "source", "grid", "offset", "material", "seed"});
        WorldDesc world;
        if (const json* v = member(value, "size")) {
            world.size = ivec3(*v, childPath(path, "size"));
            world.sizeGiven = true;
        }
        checkSize(world.size, childPath(path, "size"));
        const json* generator = member(value, "generator");
        if (generator) {
            world.generator = string(*generator, childPath(path, "generator"));
            if (world.generator != "empty" && world.generator != "terrain" && world.generator != "thesis" &&
                world.generator != "file")
                fail(childPath(path, "generator"),
                     concat("unknown generator \"", world.generator, "\" (expected empty, terrain, thesis or file)"));
        }
        if (const json* v = member(value, "source")) {
            world.source = filePath(*v, childPath(path, "source"));
            if (generator && world.generator != "file")
                fail(childPath(path, "generator"), "must be \"file\" or left out when world.source is set");
            world.generator = "file";
        } else if (world.generator == "file") {
            fail(childPath(path, "source"), "required when world.generator is \"file\"");
        }
        if (const json* v = member(value, "grid")) {
            if (world.source.empty()) fail(childPath(path, "grid"), "only used with world.source");
            world.grid = string(*v, childPath(path, "grid"));
        }
        if (const json* v = member(value, "offset")) {
            if (world.source.empty()) fail(childPath(path, "offset"), "only used with world.source");
            world.offset = ivec3(*v, childPath(path, "offset"));
            // Beyond one maximal edge either way the source misses the world entirely; the bound
            // also keeps offset + size far from int overflow for the code that places the source.
            for (int axis = 0; axis < 3; ++axis)
                if (std::abs(world.offset[axis]) > kMaxVolumeEdge)
                    fail(childPath(path, "offset"), concat("components must be between ", -kMaxVolumeEdge, " and ", kMaxVolumeEdge));
        }
        if (const json* v = member(value, "material")) {
            world.material = materialId(*v, childPath(path, "material"));
            world.materialGiven = true;
        }
        if (const json* v = member(value, "seed"))
            world.seed = uint32_t(integer(*v, childPath(path, "seed"), 0, std::numeric_limits<uint32_t>::max()));
        return world;
    }

    std::vector<MaterialDesc> parseMaterials(const json& value, const std::string& path) const
    {
        std::vector<MaterialDesc> materials;
        std::map<int, size_t> seen;
        for (size_t i = 0; i < array(value, path).size(); ++i) {
            const std::string at = indexPath(path, i);
            const json& entry = value[i];
            checkKeys(entry, at, {"id", "color", "reflect", "falling"});
            MaterialDesc desc;
            desc.id = intValue(requireMember(entry, at, "id"), childPath(at, "id"), 1, 255);
            auto [previous, inserted] = seen.emplace(desc.id, i);
            if (!inserted)
                fail(childPath(at, "id"), concat("material ", desc.id, " is already defined by ", indexPath(path, previous->second)));
            // Fields left out keep the built-in material's value (e.g. restyle stone, keep it solid).
            desc.material = defaultMaterial(desc.id);
            if (const json* v = member(entry, "color")) {
                desc.material.color = vec3(*v, childPath(at, "color"));
                for (int c = 0; c < 3; ++c)
                    if (desc.material.color[c] < 0.0f || desc.material.color[c] > 1.0f)
                        fail(childPath(at, "color"), "components must be between 0 and 1");
            }
            if (const json* v = member(entry, "reflect")) desc.material.reflect = floatInRange(*v, childPath(at, "reflect"), 0.0, 1.0);
            if (const json* v = member(entry, "falling")) desc.material.falling = boolean(*v, childPath(at, "falling"));
            materials.push_back(desc);
        }
        return materials;
    }

    ShapeDesc parseShape(const json& value, const std::string& path) const
    {
        expectObject(value, path);
        if (value.size() != 1) fail(path, "expected an object with exactly one of: sphere, box, vdb, file");
        const std::string kind = value.begin().key();
        const std::string at = childPath(path, kind);
        const json& body = value.begin().value();
        ShapeDesc shape;
        if (kind == "sphere") {
            checkKeys(body, at, {"radius"});
            shape.kind = ShapeDesc::Kind::Sphere;
            const std::string radiusPath = childPath(at, "radius");
            shape.radius = floatValue(requireMember(body, at, "radius"), radiusPath);
            if (!(shape.radius > 0.0f)) fail(radiusPath, concat("must be positive, got ", shape.radius));
            const double diameter = std::ceil(2.0 * double(shape.radius));
            if (diameter > double(kMaxVolumeEdge)) fail(radiusPath, concat("sphere of radius ", shape.radius, " is too large"));
            checkSize(glm::ivec3(int(diameter)), radiusPath);
        } else if (kind == "box") {
            checkKeys(body, at, {"size"});
            shape.kind = ShapeDesc::Kind::Box;
            shape.size = ivec3(requireMember(body, at, "size"), childPath(at, "size"));
            checkSize(shape.size, childPath(at, "size"));
        } else if (kind == "vdb") {
            checkKeys(body, at, {"path", "grid"});
            shape.kind = ShapeDesc::Kind::Vdb;
            shape.path = filePath(requireMember(body, at, "path"), childPath(at, "path"));
            if (const json* v = member(body, "grid")) shape.grid = string(*v, childPath(at, "grid"));
        } else if (kind == "file") {
            checkKeys(body, at, {"path"});
            shape.kind = ShapeDesc::Kind::File;
            shape.path = filePath(requireMember(body, at, "path"), childPath(at, "path"));
        } else {
            fail(at, "unknown shape (expected sphere, box, vdb or file)");
        }
        return shape;
    }

    glm::quat quaternion(const json& value, const std::string& path) const
    {
        if (!value.is_array() || value.size() != 4) fail(path, "expected an array of 4 numbers [w, x, y, z]");
        double q[4];
        for (size_t i = 0; i < 4; ++i) {
            if (!value[i].is_number()) fail(path, "expected an array of 4 numbers [w, x, y, z]");
            q[i] = number(value[i], indexPath(path, i));
        }
        const double length = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(length > 1e-12)) fail(path, "quaternion has zero length");
        return glm::quat(float(q[0] / length), float(q[1] / length), float(q[2] / length), float(q[3] / length));
    }

    std::vector<EntityDesc> parseEntities(const json& value, const std::string& path) const
    {
        std::vector<EntityDesc> entities;
        std::map<std::string, size_t> names;
        for (size_t i = 0; i < array(value, path).size(); ++i) {
            const std::string at = indexPath(path, i);
            const json& entry = value[i];
            checkKeys(entry, at,
                      {"name", "shape", "material", "position", "rotation", "velocity", "angular_velocity", "dynamic"});
            EntityDesc entity;
            entity.name = concat("entity", i);
            if (const json* v = member(entry, "name")) {
                entity.name = string(*v, childPath(at, "name"));
                if (entity.name.empty()) fail(childPath(at, "name"), "must not be empty");
                if (entity.name == "world") fail(childPath(at, "name"), "\"world\" is reserved for the world volume (edit targets)");
            }
            auto [previous, inserted] = names.emplace(entity.name, i);
            if (!inserted)
                fail(childPath(at, "name"), concat("duplicate entity name \"", entity.name, "\" (also ",
                                                   indexPath(path, previous->second), ")"));
            if (const json* v = member(entry, "shape")) entity.shape = parseShape(*v, childPath(at, "shape"));
            if (const json* v = member(entry, "material")) {
                entity.material = materialId(*v, childPath(at, "material"));
                entity.materialGiven = true;
            }
            if (const json* v = member(entry, "position")) entity.position = vec3(*v, childPath(at, "position"));
            if (const json* v = member(entry, "rotation")) entity.rotation = quaternion(*v, childPath(at, "rotation"));
            if (const json* v = member(entry, "velocity")) entity.velocity = vec3(*v, childPath(at, "velocity"));
            if (const json* v = member(entry, "angular_velocity"))
                entity.angularVelocity = vec3(*v, childPath(at, "angular_velocity"));
            if (const json* v = member(entry, "dynamic")) entity.dynamic = boolean(*v, childPath(at, "dynamic"));
            entities.push_back(std::move(entity));
        }
        return entities;
    }

    CameraDesc parseCamera(const json& value, const std::string& path) const
    {
        checkKeys(value, path, {"position", "look_at", "fov_deg"});
        CameraDesc camera;
        if (const json* v = member(value, "position")) camera.position = vec3(*v, childPath(path, "position"));
        if (const json* v = member(value, "look_at")) camera.lookAt = vec3(*v, childPath(path, "look_at"));
        if (const json* v = member(value, "fov_deg")) {
            const std::string at = childPath(path, "fov_deg");
            camera.fovDeg = floatValue(*v, at);
            if (!(camera.fovDeg > 0.0f && camera.fovDeg < 180.0f))
                fail(at, concat("must be between 0 and 180 degrees (both excluded), got ", camera.fovDeg));
        }
        return camera;
    }

    // The camera basis of DESIGN.md needs a view direction that is neither zero nor vertical
    // (right = normalize(cross(forward, up)) is undefined for a vertical forward).
    void checkCamera(const CameraDesc& camera) const
    {
        const glm::dvec3 forward = glm::dvec3(camera.lookAt) - glm::dvec3(camera.position);
        const double length = glm::length(forward);
        if (!(length > 0.0)) fail("camera.look_at", "equals camera.position: the camera has no view direction");
        if (std::hypot(forward.x, forward.z) <= 1e-6 * length)
            fail("camera.look_at", "the view direction is vertical, so the camera's right vector is undefined; "
                                   "move look_at sideways a little");
    }

    SunDesc parseSun(const json& value, const std::string& path) const
    {
        checkKeys(value, path, {"direction", "shadows"});
        SunDesc sun;
        if (const json* v = member(value, "direction")) {
            const std::string at = childPath(path, "direction");
            const glm::dvec3 direction(vec3(*v, at));
            const double length = glm::length(direction);
            if (!(length > 1e-12)) fail(at, "direction has zero length");
            sun.direction = glm::vec3(direction / length);
        }
        if (const json* v = member(value, "shadows")) sun.shadows = boolean(*v, childPath(path, "shadows"));
        return sun;
    }

    RenderDesc parseRender(const json& value, const std::string& path) const
    {
        checkKeys(value, path, {"width", "height", "reflections", "median_filter", "octree", "leaf_size"});
        RenderDesc render;
        if (const json* v = member(value, "width")) render.width = intValue(*v, childPath(path, "width"), 1, kMaxImageEdge);
        if (const json* v = member(value, "height")) render.height = intValue(*v, childPath(path, "height"), 1, kMaxImageEdge);
        if (const json* v = member(value, "reflections"))
            render.reflections = intValue(*v, childPath(path, "reflections"), 0, kMaxReflections);
        if (const json* v = member(value, "median_filter")) render.medianFilter = boolean(*v, childPath(path, "median_filter"));
        if (const json* v = member(value, "octree")) render.useOctree = boolean(*v, childPath(path, "octree"));
        if (const json* v = member(value, "leaf_size")) {
            const std::string at = childPath(path, "leaf_size");
            render.leafSize = intValue(*v, at, 4, 64);
            if ((render.leafSize & (render.leafSize - 1)) != 0)
                fail(at, concat("must be a power of two (4, 8, 16, 32 or 64), got ", render.leafSize));
        }
        return render;
    }

    PhysicsDesc parsePhysics(const json& value, const std::string& path) const
    {
        checkKeys(value, path, {"gravity", "dt", "voxel_size_m"});
        PhysicsDesc physics;
        if (const json* v = member(value, "gravity")) physics.gravity = vec3(*v, childPath(path, "gravity"));
        if (const json* v = member(value, "dt")) {
            const std::string at = childPath(path, "dt");
            physics.dt = floatValue(*v, at);
            if (!(physics.dt > 0.0f && physics.dt <= 1.0f)) fail(at, concat("must be in (0, 1] seconds, got ", physics.dt));
        }
        if (const json* v = member(value, "voxel_size_m")) {
            const std::string at = childPath(path, "voxel_size_m");
            physics.voxelSizeM = floatValue(*v, at);
            if (!(physics.voxelSizeM > 0.0f)) fail(at, concat("must be positive, got ", physics.voxelSizeM));
        }
        return physics;
    }

    std::vector<EditDesc> parseEdits(const json& value, const std::string& path,
                                     const std::vector<EntityDesc>& entities) const
    {
        std::vector<EditDesc> edits;
        for (size_t i = 0; i < array(value, path).size(); ++i) edits.push_back(parseEdit(value[i], indexPath(path, i), entities));
        return edits;
    }

    EditDesc parseEdit(const json& entry, const std::string& at, const std::vector<EntityDesc>& entities) const
    {
        expectObject(entry, at);
        const std::string opName = string(requireMember(entry, at, "op"), childPath(at, "op"));
        constexpr EditOp kOps[] = {EditOp::SetVoxel, EditOp::FillSphere,  EditOp::CarveSphere, EditOp::FillBox,
                                   EditOp::CarveBox, EditOp::FillCapsule, EditOp::CarveCapsule, EditOp::Paint};
        bool found = false;
        EditDesc edit;
        for (EditOp op : kOps) {
            if (opName == editOpName(op)) {
                edit.command.op = op;
                found = true;
            }
        }
        if (!found)
            fail(childPath(at, "op"), concat("unknown op \"", opName, "\" (expected set, fill_sphere, carve_sphere, fill_box, "
                                             "carve_box, fill_capsule, carve_capsule or paint)"));

        // Keys each op takes besides frame/op/target; every one of them is required.
        std::vector<std::string> fields;
        switch (edit.command.op) {
        case EditOp::SetVoxel: fields = {"at", "material"}; break;
        case EditOp::FillSphere: fields = {"center", "radius", "material"}; break;
        case EditOp::CarveSphere: fields = {"center", "radius"}; break;
        case EditOp::FillBox: fields = {"min", "max", "material"}; break;
        case EditOp::CarveBox: fields = {"min", "max"}; break;
        case EditOp::FillCapsule: fields = {"from", "to", "radius", "material"}; break;
        case EditOp::CarveCapsule: fields = {"from", "to", "radius"}; break;
        case EditOp::Paint: fields = {"center", "radius", "material"}; break;
        }
        static const std::set<std::string> kAllFields = {"frame", "op", "target", "min", "max", "center", "radius",
                                                         "from", "to", "at", "material"};
        for (auto it = entry.begin(); it != entry.end(); ++it) {
            const std::string& key = it.key();
            if (!kAllFields.count(key)) fail(childPath(at, key), "unknown key");
            if (key != "frame" && key != "op" && key != "target" && std::find(fields.begin(), fields.end(), key) == fields.end())
                fail(childPath(at, key), concat("not used by op \"", opName, "\""));
        }
        for (const std::string& field : fields)
            if (!member(entry, field.c_str())) fail(childPath(at, field), concat("required by op \"", opName, "\""));

        if (const json* v = member(entry, "frame")) edit.frame = intValue(*v, childPath(at, "frame"), 0);
        if (const json* v = member(entry, "target")) {
            const std::string target = string(*v, childPath(at, "target"));
            bool known = target == "world";
            for (const EntityDesc& entity : entities) known = known || entity.name == target;
            if (!known) fail(childPath(at, "target"), concat("no entity named \"", target, "\" (and not \"world\")"));
            if (target != "world") edit.target = target;
        }

        EditCommand& command = edit.command;
        for (const std::string& field : fields) {
            const json& v = entry[field];
            const std::string fieldPath = childPath(at, field);
            if (field == "at") command.at = ivec3(v, fieldPath);
            else if (field == "min") command.min = ivec3(v, fieldPath);
            else if (field == "max") command.max = ivec3(v, fieldPath);
            else if (field == "center") command.center = vec3(v, fieldPath);
            else if (field == "from") command.from = vec3(v, fieldPath);
            else if (field == "to") command.to = vec3(v, fieldPath);
            else if (field == "radius") {
                command.radius = floatValue(v, fieldPath);
                if (!(command.radius >= 0.0f)) fail(fieldPath, concat("must not be negative, got ", command.radius));
            } else if (field == "material") {
                // set may clear a voxel (0); fills and paint need a real material.
                command.material = materialId(v, fieldPath, command.op == EditOp::SetVoxel ? 0 : 1);
            }
        }
        if (command.op == EditOp::FillBox || command.op == EditOp::CarveBox) {
            if (!glm::all(glm::lessThan(command.min, command.max)))
                fail(childPath(at, "max"), "must be greater than min on every axis (boxes cover min <= voxel < max)");
        }
        return edit;
    }

    std::string displayName_;
    fs::path baseDir_;
};

} // namespace

Palette Scene::palette() const
{
    Palette palette;
    for (int id = 0; id < 256; ++id) palette.materials[size_t(id)] = defaultMaterial(id);
    for (const MaterialDesc& desc : materials)
        if (desc.id >= 1 && desc.id <= 255) palette.materials[size_t(desc.id)] = desc.material;
    return palette;
}

namespace {
// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest (with line and
// column for parse errors) is what a person needs.
std::string jsonMessage(const json::exception& e)
{
    std::string message = e.what();
    const size_t end = message.find("] ");
    if (message.rfind("[json.exception.", 0) == 0 && end != std::string::npos) message = message.substr(end + 2);
    return message;
}
} // namespace

Scene parseScene(const std::string& jsonText, const fs::path& baseDir, const std::string& displayName)
{
    json root;
    try {
        root = json::parse(jsonText, DuplicateKeyCheck(displayName));
    } catch (const json::exception& e) {
        throw Error(concat(displayName, ": invalid JSON: ", jsonMessage(e)));
    }
    try {
        Scene scene = SceneParser(displayName, baseDir).parse(root);
        scene.displayName = displayName;
        return scene;
    } catch (const json::exception& e) {
        // Every access is type-checked first; this only guards against a check that was missed.
        throw Error(concat(displayName, ": ", jsonMessage(e)));
    }
}

Scene loadScene(const fs::path& file)
{
    const std::string name = file.string();
    std::error_code ec;
    require(!fs::is_directory(file, ec), concat(name, ": is a folder, not a scene file"));
    std::ifstream in(file, std::ios::binary);
    require(bool(in), concat(name, ": cannot open scene file: ", std::strerror(errno)));
    std::string text;
    char buffer[65536];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
        text.append(buffer, size_t(in.gcount()));
        require(text.size() <= kMaxSceneBytes, concat(name, ": scene file larger than ", kMaxSceneBytes >> 20, " MiB"));
    }
    require(!in.bad(), concat(name, ": read error"));
    const fs::path absolute = fs::absolute(file, ec).lexically_normal();
    Scene scene = parseScene(text, absolute.parent_path(), name);
    scene.file = absolute;
    return scene;
}

} // namespace voxel
