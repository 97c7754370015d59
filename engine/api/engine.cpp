// voxel::Engine: wires the GPU context, the world simulation (edits and moving voxels), the entity
// registry and its GPU pool, the renderer and the picker, in the one order that works, behind the
// public API of include/voxel/engine.h.
#include "voxel/engine.h"

#include <map>

#include "api/scene_simulation.h"
#include "core/ecs.h"
#include "core/error.h"
#include "core/log.h"
#include "edit/picker.h"
#include "edit/simulation.h"
#include "gpu/context.h"
#include "gpu/swapchain.h"
#include "grid/count_octree.h"
#include "grid/occupancy_pyramid.h"
#include "io/scene.h"
#include "io/scene_entities.h"
#include "io/scene_world.h"
#include "world/entity_systems.h"
#include "render/renderer.h"
#include "grid/components.h"

namespace voxel {
namespace {

// Which engine entity a registry entity is (EntityId.value).
struct EngineEntity {
    uint64_t id = 0;
};

} // namespace

Version engineVersion() { return {VOXEL_VERSION_MAJOR, VOXEL_VERSION_MINOR, VOXEL_VERSION_PATCH}; }

EditCommand carveSphere(glm::vec3 center, float radius) { return EditCommand{EditOp::CarveSphere, {}, {}, center, radius}; }
EditCommand fillSphere(glm::vec3 center, float radius, MaterialId material)
{
    EditCommand c{EditOp::FillSphere, {}, {}, center, radius};
    c.material = material;
    return c;
}
EditCommand carveBox(glm::ivec3 min, glm::ivec3 max) { return EditCommand{EditOp::CarveBox, min, max}; }
EditCommand fillBox(glm::ivec3 min, glm::ivec3 max, MaterialId material)
{
    EditCommand c{EditOp::FillBox, min, max};
    c.material = material;
    return c;
}
EditCommand setVoxel(glm::ivec3 at, MaterialId material)
{
    EditCommand c{EditOp::SetVoxel};
    c.at = at;
    c.material = material;
    return c;
}

// One loaded world and its entities. Members are destroyed in reverse order: the registry (whose
// hooks release pool storage) before the pool, both before the simulation's world.
struct WorldState {
    std::unique_ptr<WorldSimulation> simulation;
    std::unique_ptr<GpuEntityPool> pool;
    std::unique_ptr<Registry> registry;
    Palette palette;
    double dt = 1.0 / 60.0;
    ~WorldState()
    {
        if (registry) registry->clear();
    }
};

struct Engine::Impl {
    explicit Impl(const EngineDesc& desc) : context([&] {
        gpu::ContextDesc contextDesc;
        contextDesc.device = desc.device;
        contextDesc.validation = desc.validation;
        for (const std::string& extension : desc.instanceExtensions) contextDesc.instanceExtensions.push_back(extension.c_str());
        if (desc.presentation) contextDesc.deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
        return contextDesc;
    }()), presentation(desc.presentation)
    {
    }
    ~Impl() { dropSurface(); }

    void dropSurface()
    {
        swapchain.reset();
        if (surface != VK_NULL_HANDLE) vkDestroySurfaceKHR(context.instance(), surface, nullptr);
        surface = VK_NULL_HANDLE;
    }

    gpu::Context context;
    bool presentation = false;
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    std::unique_ptr<gpu::Swapchain> swapchain;
    std::unique_ptr<WorldState> world;
    std::map<uint64_t, Entity> entities; // by EntityId.value: spawn order
    uint64_t nextEntity = 1;
    double time = 0.0;
    Camera camera;
    RenderSettings settings;
    std::unique_ptr<Renderer> renderer;
    std::unique_ptr<GpuPicker> picker;
    std::map<int, EditAppliedHandler> editHandlers;
    int nextToken = 1;

    // Replaces the world; the old one goes only once the new one is complete.
    void replaceWorld(const SimulationDesc& desc, double dt, const Scene* scene)
    {
        auto next = std::make_unique<WorldState>();
        next->simulation = std::make_unique<WorldSimulation>(context, desc);
        next->pool = std::make_unique<GpuEntityPool>(context);
        next->registry = std::make_unique<Registry>();
        connectEntityPool(*next->registry, *next->pool);
        next->simulation->attachEntities(next->registry.get());
        next->palette = desc.palette;
        next->dt = dt;
        std::map<uint64_t, Entity> spawned;
        uint64_t id = nextEntity;
        if (scene)
            for (Entity e : spawnSceneEntities(*scene, *next->registry)) {
                next->registry->emplace<EngineEntity>(e, EngineEntity{id});
                spawned[id++] = e;
            }
        picker.reset();
        world = std::move(next);
        entities = std::move(spawned);
        nextEntity = id;
        time = 0.0;
    }

    WorldState& state() const
    {
        require(world != nullptr, "engine: no world (call loadScene or createWorld first)");
        return *world;
    }

    Entity registryEntity(EntityId id) const
    {
        auto found = entities.find(id.value);
        require(found != entities.end(), concat("engine: entity ", id.value, " does not exist"));
        return found->second;
    }

    // Entity volumes and transforms as the GPU sees them, before a render or a pick.
    void syncEntities() { syncEntitiesToGpu(*state().registry, *state().pool); }

    GpuPicker& gpuPicker()
    {
        if (!picker) picker = std::make_unique<GpuPicker>(context, state().simulation->world(), state().pool.get());
        return *picker;
    }

    Renderer& sizedRenderer()
    {
        if (!renderer || renderer->width() != settings.width || renderer->height() != settings.height)
            renderer = std::make_unique<Renderer>(context, settings.width, settings.height);
        return *renderer;
    }

    std::optional<EntityId> idOf(Entity e) const
    {
        const EngineEntity* engineEntity = state().registry->tryGet<EngineEntity>(e);
        if (!engineEntity) return std::nullopt;
        return EntityId{engineEntity->id};
    }
};

Engine::Engine(const EngineDesc& desc) : impl_(std::make_unique<Impl>(desc)) {}
Engine::~Engine() = default;

std::string Engine::deviceName() const { return impl_->context.deviceName(); }
size_t Engine::validationMessageCount() const { return impl_->context.validationMessageCount(); }

void Engine::loadScene(const std::filesystem::path& file)
{
    Scene scene = voxel::loadScene(file);
    impl_->replaceWorld(simulationDesc(scene), scene.physics.dt, &scene);
    impl_->camera = sceneCamera(scene);
    impl_->settings = sceneRenderSettings(scene);
}

void Engine::createWorld(glm::ivec3 size)
{
    SimulationDesc desc{VoxelVolume(size), Palette{}, 32, {}, "world"};
    impl_->replaceWorld(desc, 1.0 / 60.0, nullptr);
}

glm::ivec3 Engine::worldSize() const { return impl_->state().simulation->world().size(); }
uint64_t Engine::worldSolidCount() const { return impl_->state().simulation->solidCount(); }

void Engine::setMaterial(MaterialId id, const Material& material)
{
    WorldState& world = impl_->state();
    world.palette.materials[id] = material;
    world.simulation->world().uploadPalette(world.palette);
    world.simulation->falling().setFallingMaterials(world.palette);
}

EntityId Engine::spawn(const EntitySpec& spec)
{
    WorldState& world = impl_->state();
    EntityDesc desc;
    desc.name = spec.name.empty() ? concat("entity", impl_->nextEntity) : spec.name;
    require(findEntity(desc.name) == std::nullopt, concat("spawn: an entity named '", desc.name, "' exists already"));
    switch (spec.shape) {
    case EntitySpec::Shape::Box:
        desc.shape.kind = ShapeDesc::Kind::Box;
        desc.shape.size = spec.size;
        break;
    case EntitySpec::Shape::Sphere:
        desc.shape.kind = ShapeDesc::Kind::Sphere;
        desc.shape.radius = spec.radius;
        break;
    case EntitySpec::Shape::File:
        desc.shape.kind = ShapeDesc::Kind::File;
        desc.shape.path = spec.file;
        desc.shape.grid = spec.grid;
        break;
    }
    desc.material = spec.material.value_or(1);
    desc.materialGiven = spec.material.has_value();
    desc.position = spec.position;
    desc.rotation = spec.rotation;
    desc.velocity = spec.velocity;
    desc.angularVelocity = spec.angularVelocity;
    desc.dynamic = spec.dynamic;
    Entity e = spawnEntity(desc, *world.registry, "spawn");
    EntityId id{impl_->nextEntity++};
    world.registry->emplace<EngineEntity>(e, EngineEntity{id.value});
    impl_->entities[id.value] = e;
    return id;
}

void Engine::destroy(EntityId entity)
{
    Entity e = impl_->registryEntity(entity);
    impl_->state().registry->destroy(e);
    impl_->entities.erase(entity.value);
}

std::optional<EntityId> Engine::findEntity(const std::string& name) const
{
    for (const auto& [id, e] : impl_->entities)
        if (impl_->state().registry->get<EntityName>(e).name == name) return EntityId{id};
    return std::nullopt;
}

std::vector<EntityId> Engine::entities() const
{
    std::vector<EntityId> ids;
    for (const auto& [id, e] : impl_->entities) ids.push_back(EntityId{id});
    return ids;
}

EntityState Engine::entity(EntityId entity) const
{
    Entity e = impl_->registryEntity(entity);
    Registry& registry = *impl_->state().registry;
    EntityState state;
    state.id = entity;
    state.name = registry.get<EntityName>(e).name;
    const Transform& transform = registry.get<Transform>(e);
    state.position = transform.position;
    state.rotation = transform.rotation;
    const Motion& motion = registry.get<Motion>(e);
    state.velocity = motion.velocity;
    state.angularVelocity = motion.angularVelocity;
    state.dynamic = motion.dynamic;
    const VoxelBody& body = registry.get<VoxelBody>(e);
    state.size = body.volume.size();
    state.solidVoxels = body.volume.solidCount();
    return state;
}

void Engine::setTransform(EntityId entity, glm::vec3 position, glm::quat rotation)
{
    impl_->state().registry->get<Transform>(impl_->registryEntity(entity)) = Transform{position, glm::normalize(rotation)};
}

void Engine::setVelocity(EntityId entity, glm::vec3 velocity, glm::vec3 angularVelocity)
{
    Motion& motion = impl_->state().registry->get<Motion>(impl_->registryEntity(entity));
    motion.velocity = velocity;
    motion.angularVelocity = angularVelocity;
}

void Engine::setDynamic(EntityId entity, bool dynamic) { impl_->state().registry->get<Motion>(impl_->registryEntity(entity)).dynamic = dynamic; }

void Engine::queueEdit(const Edit& edit) { impl_->state().simulation->queue().push(edit.command, edit.target); }

StepStats Engine::step(double dt)
{
    WorldState& world = impl_->state();
    world.simulation->advanceFrame();
    impl_->time += dt > 0.0 ? dt : world.dt;
    const FrameReport& report = world.simulation->lastFrame();
    for (const auto& [target, command] : report.appliedEdits) {
        EditAppliedEvent event{report.frame, target, command};
        for (const auto& [token, handler] : impl_->editHandlers) handler(event);
    }
    return {report.frame, report.appliedEdits.size(), report.edits.changedVoxels, report.falling.movedVoxels};
}

int Engine::frame() const { return impl_->state().simulation->frame(); }
double Engine::time() const { return impl_->time; }

PickHit Engine::pick(glm::vec3 origin, glm::vec3 direction, float maxDistance) const
{
    impl_->syncEntities();
    PickResult result = impl_->gpuPicker().pick(PickRequest{origin, direction, maxDistance});
    PickHit hit{result.hit, std::nullopt, result.voxel, result.normal, result.distance, result.material};
    if (result.hit && result.entity >= 0)
        impl_->state().registry->view<GpuEntity>().each([&](Entity e, GpuEntity& gpu) {
            if (int(gpu.handle) == result.entity) hit.entity = impl_->idOf(e);
        });
    return hit;
}

PickHit Engine::pickReference(glm::dvec3 origin, glm::dvec3 direction) const
{
    WorldState& world = impl_->state();
    std::vector<CpuEntity> volumes;
    std::vector<EntityId> ids;
    for (const auto& [id, e] : impl_->entities) {
        const Transform& transform = world.registry->get<Transform>(e);
        volumes.push_back({&world.registry->get<VoxelBody>(e).volume, glm::dvec3(transform.position), glm::dquat(transform.rotation)});
        ids.push_back(EntityId{id});
    }
    PickResult result = pickCpu(world.simulation->world().downloadVolume(), origin, direction, std::numeric_limits<double>::infinity(), volumes);
    PickHit hit{result.hit, std::nullopt, result.voxel, result.normal, result.distance, result.material};
    if (result.hit && result.entity >= 0) hit.entity = ids[size_t(result.entity)];
    return hit;
}

std::vector<std::string> Engine::checkInvariants() const
{
    WorldState& state = impl_->state();
    GpuWorld& world = state.simulation->world();
    std::vector<std::string> violations;
    VoxelVolume voxels = world.downloadVolume();
    if (world.doubleBuffered()) {
        // The next volume is the current one after a swap; both hold the same voxels between frames.
        world.swap();
        VoxelVolume next = world.downloadVolume();
        world.swap();
        if (next.data() != voxels.data()) violations.push_back("world: the old and new volumes differ");
    }
    CountOctree recount(world.size(), world.layout().leafSize());
    recount.build(voxels);
    if (int64_t node = firstCountMismatch(world.downloadCounts(), recount.counts()); node >= 0)
        violations.push_back(concat("world: count octree node ", node, " differs from a recount"));
    impl_->context.submitAndWait([&](VkCommandBuffer cmd) { world.recordOccupancyUpdate(cmd); });
    if (world.downloadOccupancy() != buildOccupancyPyramid(voxels)) violations.push_back("world: occupancy pyramid differs from a rebuild");
    return violations;
}

void Engine::setCamera(const Camera& camera) { impl_->camera = camera; }
const Camera& Engine::camera() const { return impl_->camera; }
void Engine::setRenderSettings(const RenderSettings& settings)
{
    require(settings.width >= 1 && settings.width <= 16384 && settings.height >= 1 && settings.height <= 16384,
            concat("render settings: image size must be 1..16384 on each side, got ", settings.width, "x", settings.height));
    impl_->settings = settings;
}
const RenderSettings& Engine::renderSettings() const { return impl_->settings; }

FrameTimings Engine::render()
{
    impl_->syncEntities();
    return impl_->sizedRenderer().render(impl_->state().simulation->world(), impl_->state().pool.get(), impl_->camera, impl_->settings);
}

std::vector<uint8_t> Engine::readColor() const
{
    require(impl_->renderer != nullptr, "engine: nothing rendered yet");
    return impl_->renderer->readColor();
}
std::vector<float> Engine::readDepth() const
{
    require(impl_->renderer != nullptr, "engine: nothing rendered yet");
    return impl_->renderer->readDepth();
}
std::vector<uint32_t> Engine::readHeat() const
{
    require(impl_->renderer != nullptr, "engine: nothing rendered yet");
    return impl_->renderer->readHeat();
}
std::vector<uint8_t> Engine::heatImage() const { return heatmapImage(readHeat()); }

VkInstance Engine::instance() const { return impl_->context.instance(); }

void Engine::setSurface(VkSurfaceKHR surface, bool vsync)
{
    require(surface == VK_NULL_HANDLE || impl_->presentation, "setSurface: the engine was made without EngineDesc::presentation");
    impl_->dropSurface();
    if (surface == VK_NULL_HANDLE) return;
    impl_->surface = surface;
    impl_->swapchain = std::make_unique<gpu::Swapchain>(impl_->context, surface, vsync);
}

void Engine::setVsync(bool vsync)
{
    if (impl_->swapchain) impl_->swapchain->setVsync(vsync);
}

bool Engine::present()
{
    require(impl_->swapchain != nullptr, "present: no surface (setSurface)");
    require(impl_->renderer != nullptr, "present: nothing rendered yet");
    Renderer& renderer = *impl_->renderer;
    return impl_->swapchain->present(renderer.colorImage(), VkExtent2D{uint32_t(renderer.width()), uint32_t(renderer.height())});
}

glm::ivec2 Engine::surfaceSize() const
{
    if (impl_->surface == VK_NULL_HANDLE) return {0, 0};
    VkSurfaceCapabilitiesKHR caps{};
    gpu::check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(impl_->context.physicalDevice(), impl_->surface, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    if (caps.currentExtent.width == std::numeric_limits<uint32_t>::max()) return {int(caps.minImageExtent.width), int(caps.minImageExtent.height)};
    return {int(caps.currentExtent.width), int(caps.currentExtent.height)};
}

int Engine::onEditApplied(EditAppliedHandler handler)
{
    int token = impl_->nextToken++;
    impl_->editHandlers[token] = std::move(handler);
    return token;
}

void Engine::unsubscribe(int token) { impl_->editHandlers.erase(token); }

} // namespace voxel
