// Renderer: the measured render policy, pipelines, per-frame parameters and readbacks.
#include "render/renderer.h"

#include <algorithm>
#include <cmath>

#include "core/env.h"
#include "core/error.h"
#include "core/log.h"
#include "shaders/beam_comp.h"
#include "shaders/beam_pyramid_comp.h"
#include "shaders/median_comp.h"
#include "shaders/raycast_comp.h"
#include "shaders/sun_entities_comp.h"
#include "shaders/sun_map_comp.h"
#include "shaders/surface_splat_comp.h"
#include "raycast_bindings.h"

namespace voxel {
namespace {

// Image sizes from which GPUs run a start pass (defaultRenderPolicy): the beam pass for frames with
// entities (their tile lists), the surface splat for all others; the world walk's lazy climbs.
constexpr size_t kBeamMinimumGpuPixels = 500'000;
constexpr size_t kSplatMinimumGpuPixels = 1'500'000;
constexpr size_t kLazyClimbMinimumGpuPixels = 1'500'000;
// Entity count up to which GPUs defer mirror rays to a pass of their own.
constexpr int kDeferMirrorsMaximumEntities = 4096;
// Listed words the surface splat keeps surface boxes for by default (voxel_types.h): a quarter of the
// world's words, at least this many. The thesis scene lists 4,790 of 32,768; a word past them splats
// its occupied cells whole, a looser bound but a correct one.
constexpr size_t kSplatBoxWordsAtLeast = 4096;

gpu::PipelineDesc raycastDesc(std::vector<uint32_t> specialization)
{
    std::vector<VkDescriptorType> bindings(RAYCAST_BINDING_COUNT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
    bindings[RAYCAST_BINDING_VOLUME] = VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE;
    bindings[RAYCAST_BINDING_VOLUME_STORAGE] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    bindings[RAYCAST_BINDING_COLOR] = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    bindings[RAYCAST_BINDING_PARAMS] = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    return {spirv_raycast, std::move(bindings), 0, "raycast", std::move(specialization)};
}

// Level table of the beam pass's bit pyramid: every occupancy level padded by one cell on each side.
gpu::BeamPyramid beamPyramid(const OccupancyLayout& occupancy)
{
    gpu::BeamPyramid pyramid{};
    int words = 0;
    for (int level = 0; level < occupancy.levelCount(); ++level) {
        glm::ivec3 padded = occupancy.cellDims(level) + 2;
        int rowWords = (padded.x + 31) / 32;
        pyramid.levels[level].dims = glm::ivec4(padded, words);
        pyramid.levels[level].rowWords = glm::ivec4(rowWords, 0, 0, 0);
        words += rowWords * padded.y * padded.z;
    }
    pyramid.totals = glm::ivec4(0, words, occupancy.levelCount(), 0);
    return pyramid;
}

gpu::PipelineDesc beamPyramidDesc(uint32_t pass)
{
    return {spirv_beam_pyramid,
            {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
             VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
            0,
            pass == 0 ? "beam occupancy" : "beam dilation",
            {pass}};
}

gpu::PipelineDesc sunMapDesc(uint32_t pass)
{
    return {spirv_sun_map,
            {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
             VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
            0,
            pass == 0 ? "sun map full cells" : "sun map heights",
            {pass}};
}

// Texels per side of the sun height map for any sun direction: a box's projection onto a line is
// at most its diagonal long, plus one texel of padding on each side and one for rounding up.
int sunMapMaxTexels(glm::ivec3 size, float texel) { return int(std::ceil(glm::length(glm::vec3(size)) / texel)) + 3; }

} // namespace

SunMapFrame sunMapFrame(glm::ivec3 size, glm::vec3 sunDirection, float texel)
{
    glm::dvec3 s = glm::normalize(glm::dvec3(sunDirection));
    // The plane's axes from the world axis least aligned with the sun, so the cross product is well conditioned.
    glm::dvec3 a = glm::abs(s);
    glm::dvec3 least = a.x <= a.y && a.x <= a.z ? glm::dvec3(1, 0, 0) : (a.y <= a.z ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1));
    glm::dvec3 u = glm::normalize(glm::cross(s, least));
    glm::dvec3 v = glm::cross(s, u);
    glm::dvec2 lo(1e300), hi(-1e300);
    double depth = 1e300;
    for (int corner = 0; corner < 8; ++corner) {
        glm::dvec3 p((corner & 1) ? size.x : 0, (corner & 2) ? size.y : 0, (corner & 4) ? size.z : 0);
        glm::dvec2 q(glm::dot(p, u), glm::dot(p, v));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
        depth = std::min(depth, glm::dot(p, s));
    }
    SunMapFrame frame;
    double scale = 1.0 / double(texel);
    // One texel of padding before the volume's projection and after it.
    frame.axisU = glm::vec4(glm::vec3(u * scale), float(1.0 - lo.x * scale));
    frame.axisV = glm::vec4(glm::vec3(v * scale), float(1.0 - lo.y * scale));
    frame.texels = glm::ivec2(glm::ceil((hi - lo) * scale)) + 3;
    frame.depthOrigin = float(depth - 1.0);
    int limit = sunMapMaxTexels(size, texel);
    frame.texels = glm::min(frame.texels, glm::ivec2(limit));
    return frame;
}

RenderPolicy defaultRenderPolicy(bool cpuDevice, int width, int height)
{
    const size_t pixels = size_t(width) * size_t(height);
    RenderPolicy p; // lavapipe's choices
    if (cpuDevice) return p;
    p.surfaceSplat = pixels >= kSplatMinimumGpuPixels;
    p.beamPass = false;
    p.entityBeamPass = pixels >= kBeamMinimumGpuPixels;
    p.tileQueue = false;
    p.beamTileScale = std::max(1, (height + 540) / 1080);
    p.beamProof = defaultBeamProof(false, p.beamTileScale);
    p.sharedLevelTable = true;
    p.storageVoxelReads = false;
    p.predicatedWorldWalk = true;
    p.lazyClimbs = pixels >= kLazyClimbMinimumGpuPixels;
    p.laneBlocks = false;
    p.deferMirrorsMaxEntities = kDeferMirrorsMaximumEntities;
    return p;
}

BeamProof defaultBeamProof(bool cpuDevice, int beamTileScale)
{
    if (cpuDevice) return {16, 0, 1};
    return {0, beamTileScale >= 2 ? 1 : 0, 8};
}

bool cpuDevicePolicy(const gpu::Context& context)
{
    return context.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU && !envFlag("VOXEL_GPU_POLICY");
}

RenderPolicy defaultRenderPolicy(const gpu::Context& context, int width, int height)
{
    return defaultRenderPolicy(cpuDevicePolicy(context), width, height);
}

StartPasses startPasses(const RenderPolicy& policy, bool entities)
{
    // The splat bounds every tile's start; the beam pass then runs only for the entity lists and the
    // tile queue, and where both run a ray starts at the later of their bounds.
    StartPasses passes;
    passes.splat = policy.surfaceSplat;
    passes.beam = entities ? policy.entityBeamPass : policy.beamPass && (!policy.surfaceSplat || policy.tileQueue);
    return passes;
}

bool defersMirrors(const RenderPolicy& policy, int bounces, uint32_t entityCount)
{
    return bounces > 0 && int64_t(entityCount) >= policy.deferMirrorsMinEntities && int64_t(entityCount) <= policy.deferMirrorsMaxEntities;
}

gpu::ComputePipeline& Renderer::raycastVariant(int flags, int bounces, bool entities, RaycastPass pass, TileSource tiles)
{
    uint32_t key = uint32_t(flags) | uint32_t(bounces) << 8 | uint32_t(entities) << 16 | uint32_t(pass) << 17 | uint32_t(tiles) << 19;
    for (auto& v : variants_)
        if (v.key == key) return v.pipeline;
    const RenderPolicy& p = policy_;
    bool singleTraceSite = p.singleTraceSite && entities && bounces > 0 && pass == RaycastPass::Whole;
    bool entitiesFirst = singleTraceSite ? p.entitiesFirstAtSingleTraceSite : p.entitiesFirst;
    // Same descriptor layout as raycast_, so the descriptor sets made for raycast_ fit every variant.
    // The constants in raycast.comp's order (constant_id = index).
    variants_.push_back({key, gpu::ComputePipeline(context_, raycastDesc({uint32_t(flags), uint32_t(bounces), entities ? 1u : 0u, p.sharedLevelTable ? 1u : 0u,
                                                                          p.storageVoxelReads ? 1u : 0u, p.predicatedWorldWalk ? 1u : 0u,
                                                                          singleTraceSite ? 1u : 0u, entitiesFirst ? 1u : 0u,
                                                                          pass == RaycastPass::DeferMirrors ? 1u : 0u, pass == RaycastPass::Mirrors ? 1u : 0u,
                                                                          p.predicatedWorldWalk && p.lazyClimbs ? 1u : 0u, p.laneBlocks ? 1u : 0u,
                                                                          uint32_t(tiles)}))});
    return variants_.back().pipeline;
}

Renderer::Renderer(gpu::Context& context, int width, int height)
    : Renderer(context, width, height, defaultRenderPolicy(context, width, height))
{
}

Renderer::Renderer(gpu::Context& context, int width, int height, const RenderPolicy& policy)
    : context_(context), width_(width), height_(height), policy_(policy), timestamps_(context, 7)
{
    require(width > 0 && height > 0 && width <= 16384 && height <= 16384,
            concat("render: image size ", width, "x", height, " out of range 1..16384"));
    const BeamProof& proof = policy.beamProof;
    require(proof.refineCells >= 0 && proof.stretchRounds >= 0, "render: beam proof counts must be >= 0");
    require(proof.segments >= 1 && proof.segments <= 64 && (proof.segments & (proof.segments - 1)) == 0,
            "render: beam segments must be a power of two in 1..64");
    require(policy.beamTileScale >= 1 && policy.beamTileScale <= 16, "render: beam tile scale must be 1..16");
    require(policy.sunMapTexel == 0.0f || (policy.sunMapTexel >= 0.5f && policy.sunMapTexel <= 64.0f),
            "render: sun map texel must be 0 (off) or 0.5..64 voxels");
    gpu::ImageDesc colorDesc;
    colorDesc.extent = {uint32_t(width), uint32_t(height), 1};
    colorDesc.name = "colour image";
    color_ = gpu::Image(context, colorDesc);
    filtered_ = gpu::Image(context, colorDesc);
    size_t pixels = size_t(width) * size_t(height);
    depth_ = gpu::Buffer(context, {pixels * sizeof(float)});
    heat_ = gpu::Buffer(context, {pixels * sizeof(uint32_t)});
    params_ = gpu::Buffer(context, {sizeof(gpu::RenderParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "render params"});

    raycast_ = gpu::ComputePipeline(context, raycastDesc({}));
    noEntities_ = gpu::Buffer(context, {256});
    size_t tiles = size_t((width + RAYCAST_GROUP_X - 1) / RAYCAST_GROUP_X) * size_t((height + RAYCAST_GROUP_Y - 1) / RAYCAST_GROUP_Y);
    beams_ = gpu::Buffer(context, {tiles * sizeof(gpu::BeamStart)});
    tileCount_ = int(tiles);
    tileQueueBuffer_ = gpu::Buffer(context, {(TILE_QUEUE_FIRST + tiles) * sizeof(uint32_t),
                                             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                 VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                             gpu::MemoryUsage::DeviceLocal, "tile queue"});
    for (uint32_t collect : {0u, 1u})
        beam_[collect] = gpu::ComputePipeline(context, {spirv_beam,
                                                        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                                         VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                         VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                         VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                         VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                                        0,
                                                        "beam",
                                                        {collect, uint32_t(proof.segments), uint32_t(proof.refineCells),
                                                         uint32_t(proof.stretchRounds), policy.tileQueue ? 1u : 0u}});

    // The surface splat's tile pyramid: each level's tiles twice as wide and high as the last's, up to
    // the first level with at most SPLAT_LEVEL_SPAN tiles a side (voxel_types.h).
    int splatTiles = 0;
    for (int level = 0;; ++level) {
        int tileW = 1 << (SPLAT_TILE_SHIFT_X + SPLAT_LEVEL_SHIFT * level), tileH = 1 << (SPLAT_TILE_SHIFT_Y + SPLAT_LEVEL_SHIFT * level);
        glm::ivec2 dims((width + tileW - 1) / tileW, (height + tileH - 1) / tileH);
        require(level < SPLAT_MAX_LEVELS, "render: surface splat pyramid deeper than SPLAT_MAX_LEVELS");
        splatLevels_[level] = glm::ivec4(dims, splatTiles, 0);
        splatTiles += dims.x * dims.y;
        splatLevelCount_ = level + 1;
        if (dims.x <= SPLAT_LEVEL_SPAN && dims.y <= SPLAT_LEVEL_SPAN) break;
    }
    splatNearEnd_ = splatTiles;
    // The pyramid, then the near end and the levels written.
    tileStarts_ = gpu::Buffer(context, {(size_t(splatNearEnd_) + 2) * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                        gpu::MemoryUsage::DeviceLocal, "surface splat tile starts"});
    // The splat's three forms (surface_splat.comp's kMode) share one set layout, so one set serves all.
    auto splatDesc = [](uint32_t mode, const char* name) {
        return gpu::PipelineDesc{spirv_surface_splat,
                                 {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                 sizeof(glm::ivec4),
                                 name,
                                 {mode}};
    };
    splatList_ = gpu::ComputePipeline(context, splatDesc(0, "surface splat word list"));
    splat_ = gpu::ComputePipeline(context, splatDesc(1, "surface splat"));
    splatNear_ = gpu::ComputePipeline(context, splatDesc(2, "surface splat near the camera"));

    beamOccupancy_ = gpu::ComputePipeline(context, beamPyramidDesc(0));
    beamDilation_ = gpu::ComputePipeline(context, beamPyramidDesc(1));
    sunFull_ = gpu::ComputePipeline(context, sunMapDesc(0));
    sunHeights_ = gpu::ComputePipeline(context, sunMapDesc(1));
    sunEntities_ = gpu::ComputePipeline(context, {spirv_sun_entities,
                                                  {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                   VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                                  0,
                                                  "sun grid entities"});
    median_ = gpu::ComputePipeline(context, {spirv_median, {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}, 0, "median"});
    medianSet_ = gpu::DescriptorSet(context, median_);
    medianSet_.bind(0, color_).bind(1, filtered_);
}

Renderer::BoundSet& Renderer::setsFor(GpuWorld& world, const GpuEntityPool* entities)
{
    const gpu::Image* volume = &world.current();
    uint64_t entitySerial = entities ? entities->serial() : 0;
    for (auto& bound : sets_)
        if (bound.world == world.serial() && bound.volume == volume && bound.entities == entitySerial) {
            bound.lastUsed = ++setUses_;
            return bound;
        }
    // Sets of worlds and pools that are gone are never asked for again: past a few, the least recently
    // used goes. (None is in flight: a frame is recorded after the previous one finished, see record().)
    if (sets_.size() >= kMaxBoundSets)
        sets_.erase(std::min_element(sets_.begin(), sets_.end(), [](const BoundSet& a, const BoundSet& b) { return a.lastUsed < b.lastUsed; }));
    BoundSet bound;
    bound.lastUsed = ++setUses_;
    bound.world = world.serial();
    bound.volume = volume;
    bound.entities = entitySerial;
    bound.set = gpu::DescriptorSet(context_, raycast_);
    bound.set.bind(RAYCAST_BINDING_VOLUME, world.current())
        .bind(RAYCAST_BINDING_VOLUME_STORAGE, world.current())
        .bind(RAYCAST_BINDING_OCTREE_COUNTS, world.octreeCounts())
        .bind(RAYCAST_BINDING_OCCUPANCY, world.occupancyWords())
        .bind(RAYCAST_BINDING_PARAMS, params_)
        .bind(RAYCAST_BINDING_PALETTE, world.palette())
        .bind(RAYCAST_BINDING_COLOR, color_)
        .bind(RAYCAST_BINDING_DEPTH, depth_)
        .bind(RAYCAST_BINDING_HEAT, heat_)
        .bind(RAYCAST_BINDING_BEAMS, beams_)
        .bind(RAYCAST_BINDING_MIRROR_RECORDS, mirrorRecords_.handle() != VK_NULL_HANDLE ? mirrorRecords_ : noEntities_)
        .bind(RAYCAST_BINDING_TILE_QUEUE, tileQueueBuffer_)
        .bind(RAYCAST_BINDING_TILE_STARTS, tileStarts_);
    bound.set.bind(RAYCAST_BINDING_ENTITY_RECORDS, entities ? entities->records() : noEntities_)
        .bind(RAYCAST_BINDING_BVH_NODES, entities ? entities->bvhNodes() : noEntities_)
        .bind(RAYCAST_BINDING_BVH_ENTITIES, entities ? entities->bvhEntities() : noEntities_)
        .bind(RAYCAST_BINDING_ENTITY_VOXELS, entities ? entities->voxels() : noEntities_)
        .bind(RAYCAST_BINDING_ENTITY_COUNTS, entities ? entities->counts() : noEntities_);
    glm::ivec3 splatWordDims = world.occupancyLayout().wordDims(0);
    // The list packs a word's coordinates into 10 bits each (voxel_types.h): 16,384 voxels a side.
    require(glm::all(glm::lessThanEqual(splatWordDims, glm::ivec3(1024))), "render: world wider than 16384 voxels for the surface splat's word list");
    // The list's coordinates for every word of the world, the surface boxes (32 uints a word) for the
    // first splatBoxWords listed words; the later ones splat their occupied cells whole.
    size_t splatWordCount = size_t(splatWordDims.x) * size_t(splatWordDims.y) * size_t(splatWordDims.z);
    bound.splatBoxWords = policy_.splatBoxWords > 0 ? std::min(splatWordCount, policy_.splatBoxWords)
                                                    : std::min(splatWordCount, std::max(kSplatBoxWordsAtLeast, splatWordCount / 4));
    bound.splatWords = gpu::Buffer(context_, {(SPLAT_WORDS_FIRST + splatWordCount + 32 * bound.splatBoxWords) * sizeof(uint32_t),
                                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                              gpu::MemoryUsage::DeviceLocal, "surface splat words"});
    bound.splatSet = gpu::DescriptorSet(context_, splat_);
    bound.splatSet.bind(0, params_).bind(1, world.occupancyWords()).bind(2, tileStarts_).bind(3, bound.splatWords).bind(4, world.current()).bind(5, world.octreeCounts());

    // Scratch of the rebuilds (the beam pyramid's occupancy rows, then the sun map's full cells): each
    // build writes and reads it within the frame's rebuild passes, so one buffer serves both.
    bound.pyramid = beamPyramid(world.occupancyLayout());
    bound.pyramidInfo = gpu::Buffer(context_, {sizeof(gpu::BeamPyramid), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, gpu::MemoryUsage::HostVisible, "beam pyramid"});
    bound.pyramidInfo.upload(&bound.pyramid, sizeof(bound.pyramid));
    size_t pyramidBytes = size_t(std::max(1, bound.pyramid.totals.y)) * sizeof(uint32_t);
    glm::ivec3 words0 = world.occupancyLayout().wordDims(0);
    size_t fullBytes = size_t(words0.x) * size_t(words0.y) * size_t(words0.z) * sizeof(uint64_t);
    bound.buildScratch = gpu::Buffer(context_, {std::max(pyramidBytes, fullBytes)});
    bound.pyramidBits = gpu::Buffer(context_, {pyramidBytes});
    bound.pyramidSet = gpu::DescriptorSet(context_, beamOccupancy_);
    bound.pyramidSet.bind(0, world.occupancyWords()).bind(1, params_).bind(2, bound.pyramidInfo).bind(3, bound.buildScratch)
        .bind(4, bound.pyramidBits);

    // The sun height map, sized for any sun direction at the current texel edge.
    int texels = policy_.sunMapTexel > 0.0f ? sunMapMaxTexels(world.size(), policy_.sunMapTexel) : 1;
    bound.sunHeights = gpu::Buffer(context_, {size_t(texels) * size_t(texels) * sizeof(uint32_t)});
    bound.set.bind(RAYCAST_BINDING_SUN_HEIGHTS, bound.sunHeights);
    bound.sunSet = gpu::DescriptorSet(context_, sunFull_);
    bound.sunSet.bind(0, world.current()).bind(1, params_).bind(2, world.occupancyWords()).bind(3, bound.buildScratch).bind(4, bound.sunHeights);

    // Entity lists: the beam tiles' (sized for the finest, one raycast tile each), then the sun grid's.
    int sunCells = entities && policy_.sunMapTexel > 0.0f ? (texels + SUN_CELL_TEXELS - 1) / SUN_CELL_TEXELS : 0;
    bound.sunListsFirst = tileCount_ * TILE_LIST_INTS;
    bound.sceneLists = gpu::Buffer(context_, {(size_t(bound.sunListsFirst) + size_t(sunCells) * size_t(sunCells) * SUN_LIST_INTS) * sizeof(int32_t)});
    bound.set.bind(RAYCAST_BINDING_TILE_ENTITIES, bound.sceneLists);
    if (entities) {
        bound.sunEntitySet = gpu::DescriptorSet(context_, sunEntities_);
        bound.sunEntitySet.bind(0, params_).bind(1, entities->records()).bind(2, entities->bvhEntities()).bind(3, bound.sceneLists);
    }

    bound.beamSet = gpu::DescriptorSet(context_, beam_[0]);
    bound.beamSet.bind(0, params_).bind(1, bound.pyramidInfo).bind(2, bound.pyramidBits).bind(3, beams_).bind(6, bound.sceneLists)
        .bind(7, world.occupancyWords()).bind(9, tileQueueBuffer_);
    if (entities)
        bound.beamSet.bind(4, entities->bvhNodes()).bind(5, entities->bvhEntities()).bind(8, entities->records());
    else
        bound.beamSet.bind(4, noEntities_).bind(5, noEntities_).bind(8, noEntities_);
    sets_.push_back(std::move(bound));
    return sets_.back();
}

size_t Renderer::worldStructureBytes(const GpuWorld& world) const
{
    for (const auto& bound : sets_)
        if (bound.world == world.serial())
            return size_t(bound.pyramidBits.size() + bound.buildScratch.size() + bound.sunHeights.size() + bound.splatWords.size());
    return 0;
}

void Renderer::record(VkCommandBuffer cmd, GpuWorld& world, const GpuEntityPool* entities, const Camera& camera,
                      const RenderSettings& settings)
{
    require(settings.width == width_ && settings.height == height_, "render: settings size differs from the renderer's images");
    CameraBasis basis = cameraBasis(camera);
    gpu::RenderParams params{};
    params.cameraPosition = glm::vec4(camera.position, 0.0f);
    params.cameraForward = glm::vec4(glm::vec3(basis.forward), 0.0f);
    params.cameraRight = glm::vec4(glm::vec3(basis.right * basis.tanHalfFov * double(width_) / double(height_)), 0.0f);
    params.cameraUp = glm::vec4(glm::vec3(basis.up * basis.tanHalfFov), 0.0f);
    params.sunDirection = glm::vec4(glm::normalize(settings.sunDirection), 0.0f);
    params.skyColor = glm::vec4(0.38f, 0.58f, 0.86f, settings.ambient);
    bool hasEntities = entities && entities->entityCount() > 0;
    StartPasses passes = settings.useOctree && settings.beam ? startPasses(policy_, hasEntities) : StartPasses{};
    bool splat = passes.splat, beam = passes.beam;
    int flags = (settings.useOctree ? RENDER_FLAG_OCTREE : 0) | (settings.shadows ? RENDER_FLAG_SHADOWS : 0) | (beam ? RENDER_FLAG_BEAM : 0) |
                (splat ? RENDER_FLAG_SPLAT : 0);
    params.image = glm::ivec4(width_, height_, flags, std::clamp(settings.reflections, 0, 8));
    params.entities = entities ? glm::ivec4(int(entities->entityCount()), int(entities->bvhNodeCount()), -1, 0) : glm::ivec4(0, 0, -1, 0);
    int beamScale = policy_.beamTileScale;
    int beamTilesX = (width_ + RAYCAST_GROUP_X * beamScale - 1) / (RAYCAST_GROUP_X * beamScale);
    int beamTilesY = (height_ + RAYCAST_GROUP_Y * beamScale - 1) / (RAYCAST_GROUP_Y * beamScale);
    params.beam = glm::ivec4(beamScale, beamTilesX, beamTilesY, 0);
    params.splat = glm::ivec4(splat ? splatLevelCount_ : 0, splatNearEnd_, 0, 0);
    for (int level = 0; level < splatLevelCount_; ++level) params.splatLevels[level] = splatLevels_[level];
    params.octree = world.octreeInfo();
    params.occupancy = world.occupancyInfo();
    // Shadow rays stop above the world's highest point in their sun height map texel (octree mode).
    bool sunMap = settings.useOctree && settings.shadows && policy_.sunMapTexel > 0.0f;
    if (sunMap) {
        SunMapFrame frame = sunMapFrame(world.size(), params.sunDirection, policy_.sunMapTexel);
        params.sunAxisU = frame.axisU;
        params.sunAxisV = frame.axisV;
        params.sunMap = glm::ivec4(frame.texels, 0, 0);
        params.sunDirection.w = frame.depthOrigin;
    }
    bool sunGrid = sunMap && entities && entities->entityCount() > 0;
    if (sunGrid) {
        params.entities.z = tileCount_ * TILE_LIST_INTS;
        params.sunMap.z = (params.sunMap.x + SUN_CELL_TEXELS - 1) / SUN_CELL_TEXELS;
        params.sunMap.w = (params.sunMap.y + SUN_CELL_TEXELS - 1) / SUN_CELL_TEXELS;
    }
    BoundSet& sets = setsFor(world, entities);
    params.splat.z = int(sets.splatBoxWords);
    // The parameters are host-visible and written before the submit; one frame in flight at a time.
    params_.upload(&params, sizeof(params));
    settingsMedian_ = settings.medianFilter;

    timestamps_.reset(cmd);
    timestamps_.write(cmd, 0, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT);
    // Structures derived from the voxels follow them only when they changed.
    lastRebuilt_ = world.occupancyStale();
    world.recordOccupancyUpdate(cmd);
    if (beam && sets.pyramidVersion != world.version()) {
        sets.pyramidVersion = world.version();
        lastRebuilt_ = true;
        uint32_t wordGroups = uint32_t((sets.pyramid.totals.y + 63) / 64);
        beamOccupancy_.bind(cmd, sets.pyramidSet.handle());
        vkCmdDispatch(cmd, wordGroups, 1, 1);
        gpu::computeBarrier(cmd);
        beamDilation_.bind(cmd, sets.pyramidSet.handle()); // same layout, so the same set
        vkCmdDispatch(cmd, wordGroups, 1, 1);
        gpu::computeBarrier(cmd);
    }
    if (splat && sets.splatWordsVersion != world.version()) {
        // The splat's list of words with a surface voxel, with their boxes; the previous frame's splat read it.
        sets.splatWordsVersion = world.version();
        lastRebuilt_ = true;
        const uint32_t header[SPLAT_WORDS_FIRST] = {0u, 1u, 1u, 0u};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                             nullptr, 0, nullptr, 0, nullptr);
        vkCmdUpdateBuffer(cmd, sets.splatWords.handle(), 0, sizeof(header), header);
        gpu::computeBarrier(cmd);
        splatList_.bind(cmd, sets.splatSet.handle());
        const glm::ivec4 noNearWords(0); // the push constant is kMode 2's; every form declares it
        splatList_.pushConstants(cmd, &noNearWords, sizeof(noNearWords));
        glm::ivec3 words0 = world.occupancyLayout().wordDims(0);
        vkCmdDispatch(cmd, uint32_t(words0.x), uint32_t(words0.y), uint32_t(words0.z));
        gpu::indirectBarrier(cmd);
    }
    glm::vec3 sunDirection(params.sunDirection);
    if (sunMap && (sets.sunVersion != world.version() || sets.sunDirection != sunDirection)) {
        sets.sunVersion = world.version();
        sets.sunDirection = sunDirection;
        lastRebuilt_ = true;
        glm::ivec3 words0 = world.occupancyLayout().wordDims(0);
        sunFull_.bind(cmd, sets.sunSet.handle());
        vkCmdDispatch(cmd, uint32_t(words0.x), uint32_t(words0.y), uint32_t(words0.z));
        vkCmdFillBuffer(cmd, sets.sunHeights.handle(), 0, VK_WHOLE_SIZE, 0u);
        gpu::computeBarrier(cmd);
        sunHeights_.bind(cmd, sets.sunSet.handle()); // same layout, so the same set
        vkCmdDispatch(cmd, uint32_t(words0.x), uint32_t(words0.y), uint32_t(words0.z));
        gpu::computeBarrier(cmd);
    }
    timestamps_.write(cmd, 4);
    if (sunGrid) {
        // Entities move every frame, so their sun grid is rebuilt every frame (inside the timed passes).
        VkDeviceSize first = VkDeviceSize(sets.sunListsFirst) * sizeof(int32_t);
        vkCmdFillBuffer(cmd, sets.sceneLists.handle(), first, sets.sceneLists.size() - first, 0u);
        gpu::computeBarrier(cmd);
        sunEntities_.bind(cmd, sets.sunEntitySet.handle());
        vkCmdDispatch(cmd, (entities->entityCount() + 63) / 64, 1, 1);
        gpu::computeBarrier(cmd);
    }
    timestamps_.write(cmd, 6);
    if (splat) {
        // Every tile starts at +inf, the near end and the levels written at 0; the previous frame's
        // raycast read them, so the clear waits for it.
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 0, nullptr);
        vkCmdFillBuffer(cmd, tileStarts_.handle(), 0, VkDeviceSize(splatNearEnd_) * sizeof(uint32_t), 0x7f800000u);
        vkCmdFillBuffer(cmd, tileStarts_.handle(), VkDeviceSize(splatNearEnd_) * sizeof(uint32_t), 2 * sizeof(uint32_t), 0u);
        gpu::computeBarrier(cmd);
        // The listed words, an indirect dispatch of the count the list pass left.
        splat_.bind(cmd, sets.splatSet.handle());
        const glm::ivec4 noNearWords(0);
        splat_.pushConstants(cmd, &noNearWords, sizeof(noNearWords));
        vkCmdDispatchIndirect(cmd, sets.splatWords.handle(), 0);
        // The words whose cells may be near the camera (surface_splat.comp), for the near end: within
        // the near distance of it, plus the margins and a voxel for rounding.
        glm::vec3 right(params.cameraRight), up(params.cameraUp), eye(params.cameraPosition);
        float reach = float(SPLAT_NEAR_DEPTH) * std::sqrt(1.0f + glm::dot(right, right) + glm::dot(up, up)) + 2.0f * float(SPLAT_MARGIN) + 1.0f;
        glm::ivec3 words0 = world.occupancyLayout().wordDims(0);
        // (Clamped as floats first: a far camera's word coordinates need not fit an int.)
        glm::vec3 limit = glm::vec3(words0);
        glm::ivec3 first = glm::ivec3(glm::clamp(glm::floor((eye - reach) / 16.0f), glm::vec3(0.0f), limit));
        glm::ivec3 last = glm::ivec3(glm::clamp(glm::floor((eye + reach) / 16.0f), glm::vec3(-1.0f), limit - 1.0f));
        if (glm::all(glm::lessThanEqual(first, last))) {
            splatNear_.bind(cmd, sets.splatSet.handle());
            glm::ivec4 push(first, 0);
            splatNear_.pushConstants(cmd, &push, sizeof(push));
            glm::ivec3 count = last - first + 1;
            vkCmdDispatch(cmd, uint32_t(count.x), uint32_t(count.y), uint32_t(count.z));
        }
        gpu::computeBarrier(cmd);
    }
    bool queued = beam && policy_.tileQueue;
    lastQueued_ = queued;
    if (queued) {
        // Empty queues: dispatches of zero tiles, one workgroup high and deep. The previous frame's
        // passes read the queue, so the reset waits for them.
        const uint32_t header[TILE_QUEUE_FIRST] = {0u, 1u, 1u, 0u, 1u, 1u, 0u, 0u};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                             nullptr, 0, nullptr, 0, nullptr);
        vkCmdUpdateBuffer(cmd, tileQueueBuffer_.handle(), 0, sizeof(header), header);
        gpu::computeBarrier(cmd);
    }
    if (beam) {
        beam_[hasEntities ? 1 : 0].bind(cmd, sets.beamSet.handle());
        uint32_t tilesPerGroup = 64u / uint32_t(policy_.beamProof.segments);
        vkCmdDispatch(cmd, (uint32_t(beamTilesX * beamTilesY) + tilesPerGroup - 1) / tilesPerGroup, 1, 1);
        if (queued)
            gpu::indirectBarrier(cmd);
        else
            gpu::computeBarrier(cmd);
    }
    timestamps_.write(cmd, 3);
    lastStartPassesRan_ = beam || splat;
    bool deferred = defersMirrors(policy_, params.image.w, hasEntities ? entities->entityCount() : 0u);
    if (deferred && mirrorRecords_.handle() == VK_NULL_HANDLE) {
        // Allocated by the first frame that needs them; every set made before gets them too.
        mirrorRecords_ = gpu::Buffer(context_, {size_t(width_) * size_t(height_) * 4 * sizeof(uint32_t)});
        for (auto& bound : sets_) bound.set.bind(RAYCAST_BINDING_MIRROR_RECORDS, mirrorRecords_);
    }
    RaycastPass mainPass = deferred ? RaycastPass::DeferMirrors : RaycastPass::Whole;
    lastVariant_ = &raycastVariant(flags, params.image.w, hasEntities, mainPass, queued ? TileSource::QueuedTrace : TileSource::Grid);
    lastVariant_->bind(cmd, sets.set.handle());
    uint32_t groupsX = uint32_t((width_ + RAYCAST_GROUP_X - 1) / RAYCAST_GROUP_X), groupsY = uint32_t((height_ + RAYCAST_GROUP_Y - 1) / RAYCAST_GROUP_Y);
    if (queued) {
        vkCmdDispatchIndirect(cmd, tileQueueBuffer_.handle(), 0);
        raycastVariant(flags, params.image.w, hasEntities, mainPass, TileSource::QueuedSky).bind(cmd, sets.set.handle());
        vkCmdDispatchIndirect(cmd, tileQueueBuffer_.handle(), 3 * sizeof(uint32_t));
    } else {
        vkCmdDispatch(cmd, groupsX, groupsY, 1);
    }
    timestamps_.write(cmd, 5);
    lastDeferred_ = deferred;
    if (deferred) {
        gpu::computeBarrier(cmd);
        raycastVariant(flags, params.image.w, hasEntities, RaycastPass::Mirrors, TileSource::Grid).bind(cmd, sets.set.handle());
        vkCmdDispatch(cmd, groupsX, groupsY, 1);
    }
    timestamps_.write(cmd, 1);
    if (settings.medianFilter) {
        gpu::computeBarrier(cmd);
        median_.bind(cmd, medianSet_.handle());
        vkCmdDispatch(cmd, uint32_t((width_ + 7) / 8), uint32_t((height_ + 7) / 8), 1);
    }
    timestamps_.write(cmd, 2);
    gpu::computeBarrier(cmd);
}

FrameTimings Renderer::render(GpuWorld& world, const GpuEntityPool* entities, const Camera& camera, const RenderSettings& settings)
{
    context_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, world, entities, camera, settings); });
    return lastTimings();
}

FrameTimings Renderer::lastTimings() const
{
    std::vector<double> ms = timestamps_.readMilliseconds(7);
    FrameTimings t;
    // Slots: 0 frame start, 4 after the rebuilds, 6 after the sun grid, 3 after the beam, 5 after the
    // main pass, 1 after the raycast, 2 the end.
    t.rebuildMs = lastRebuilt_ ? ms[4] - ms[0] : 0.0;
    t.raycastMs = ms[1] - ms[4];
    t.sunGridMs = ms[6] - ms[4];
    t.beamMs = lastStartPassesRan_ ? ms[3] - ms[6] : 0.0;
    t.mainPassMs = ms[5] - ms[3];
    t.mirrorPassMs = ms[1] - ms[5];
    t.deferredMirrors = lastDeferred_;
    t.medianMs = ms[2] - ms[1];
    t.totalMs = ms[2] - ms[0];
    return t;
}

std::vector<uint8_t> Renderer::readColor()
{
    std::vector<uint8_t> rgba(size_t(width_) * size_t(height_) * 4);
    colorImage().download(rgba.data(), rgba.size());
    return rgba;
}

std::vector<float> Renderer::readDepth() { return depth_.downloadAll<float>(); }
std::vector<uint32_t> Renderer::readHeat() { return heat_.downloadAll<uint32_t>(); }

glm::uvec2 Renderer::readTileQueueCounts() const
{
    if (!lastQueued_) return glm::uvec2(0u);
    uint32_t header[TILE_QUEUE_FIRST];
    tileQueueBuffer_.download(header, sizeof(header));
    return {header[0], header[3]};
}

std::vector<uint8_t> heatmapImage(const std::vector<uint32_t>& heat, uint32_t scale)
{
    if (scale == 0) scale = std::max<uint32_t>(1, heat.empty() ? 1 : *std::max_element(heat.begin(), heat.end()));
    std::vector<uint8_t> rgba(heat.size() * 4);
    for (size_t i = 0; i < heat.size(); ++i) {
        float x = std::min(1.0f, float(heat[i]) / float(scale)) * 3.0f;
        float r = std::clamp(x, 0.0f, 1.0f), g = std::clamp(x - 1.0f, 0.0f, 1.0f), b = std::clamp(x - 2.0f, 0.0f, 1.0f);
        rgba[i * 4 + 0] = uint8_t(r * 255.0f + 0.5f);
        rgba[i * 4 + 1] = uint8_t(g * 255.0f + 0.5f);
        rgba[i * 4 + 2] = uint8_t(b * 255.0f + 0.5f);
        rgba[i * 4 + 3] = 255;
    }
    return rgba;
}

} // namespace voxel
