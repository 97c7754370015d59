// Renderer: pipelines, per-frame parameters and readbacks.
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
#include "shaders/surface_raster_vert.h"
#include "shaders/surface_splat_comp.h"

namespace voxel {
namespace {

// Image sizes from which GPUs run a start pass (see record()): the beam pass for frames with entities
// (their tile lists), the surface splat for all others.
constexpr size_t kBeamMinimumGpuPixels = 500'000;
constexpr size_t kSplatMinimumGpuPixels = 1'500'000;
// Image size from which GPUs take the world walk's lazy climbs (world_traversal.glsl). Measured on an
// H100 (thesis world, primary rays): 3840x2160 0.544 against 0.617 ms, 1920x1088 0.247 against
// 0.267, but with them at every size 1088x720 0.204 against 0.198 and 720x416 0.159 against 0.147,
// where the frame is a wave or two of workgroups and the climbs' extra loads show.
constexpr size_t kLazyClimbMinimumGpuPixels = 1'500'000;
// Listed words the surface splat keeps surface boxes for (voxel_types.h): a quarter of the world's
// words, at least this many (all of a world up to 256^3 voxels). The thesis scene lists 4,790 of
// 32,768; a word past them splats its occupied cells whole, a looser bound but a correct one.
constexpr size_t kSplatBoxWordsAtLeast = 4096;
// Entity count up to which GPUs defer mirror rays to a pass of their own (see deferMirrors).
constexpr uint32_t kDeferMirrorsMaximumEntities = 4096;

gpu::PipelineDesc raycastDesc(std::vector<uint32_t> specialization)
{
    gpu::PipelineDesc desc{spirv_raycast,
                           {VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_SAMPLED_IMAGE,
                            VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           0,
                           "raycast",
                           std::move(specialization)};
    return desc;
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

StartPasses chooseStartPasses(bool cpuDevice, size_t pixels, bool entities, int forcedSplat, bool tileQueue)
{
    // A start pass costs a GPU a fixed 0.03-0.05 ms plus its work. On an H100 (thesis scene, primary
    // rays, frame times with the pass) the splat paid at 1920x1088 (0.216 against 0.280 ms without a
    // start pass, the beam pass 0.243) and 4K (0.488 against 0.843, beam 0.522) but not at 1088x720
    // (0.195 against 0.181, beam 0.187) or 720x416 (0.161 against 0.128). lavapipe pays for work, not
    // latency, and gains from the beam pass at every size. The splat bounds every tile's start; the
    // beam pass then runs only for the entity lists and the tile queue.
    StartPasses passes;
    passes.splat = forcedSplat >= 0 ? forcedSplat != 0 : !cpuDevice && pixels >= kSplatMinimumGpuPixels;
    bool gpuChoosesNone = forcedSplat < 0 && !entities && pixels < kSplatMinimumGpuPixels;
    passes.beam = (!passes.splat || entities || tileQueue) && (cpuDevice || (pixels >= kBeamMinimumGpuPixels && !gpuChoosesNone));
    return passes;
}

int Renderer::beamTileScale() const
{
    // A beam tile holds the rays of a cone; the pass's cost goes with the number of tiles, the start it
    // proves with the cone's width in voxels. So on a GPU a beam tile spans about the angle of eight
    // pixels at 1080 rows: one raycast tile there, 2x2 at 3840x2160 (H200: 0.70 against 0.80 ms at
    // 4K, 0.36 against 0.33 ms at 1920x1088). lavapipe pays for the pixels' iterations instead.
    if (beamTileScaleSetting_ > 0) return beamTileScaleSetting_;
    if (onCpuDevice()) return 1;
    return std::max(1, (height_ + 540) / 1080);
}

void Renderer::setSunMapTexel(float texel)
{
    require(texel == 0.0f || (texel >= 0.5f && texel <= 64.0f), "render: sun map texel must be 0 (off) or 0.5..64 voxels");
    sunMapTexel_ = texel;
    sets_.clear(); // their maps are sized by the texel edge; rebuilt on the next frame
}

void Renderer::setEntitiesFirst(bool first) { entitiesFirst_ = first ? 1 : 0; }

void Renderer::setPredicatedWorldWalk(bool predicated) { predicatedWorldWalk_ = predicated ? 1 : 0; }

void Renderer::setLazyClimbs(bool lazy) { lazyClimbs_ = lazy ? 1 : 0; }

void Renderer::setLaneBlocks(bool blocks) { laneBlocks_ = blocks ? 1 : 0; }

void Renderer::setSingleTraceSite(bool single) { singleTraceSite_ = single ? 1 : 0; }

void Renderer::setDeferredMirrors(bool deferred) { deferredMirrors_ = deferred ? 1 : 0; }

bool Renderer::deferMirrors(int bounces, uint32_t entityCount) const
{
    if (bounces <= 0) return false;
    if (deferredMirrors_ >= 0) return deferredMirrors_ != 0;
    // Measured (H200, thesis world, 4K, shadows and a reflection): with 10 / 100 / 1,000 rotated
    // entities 1.62 / 2.00 / 2.94 ms deferred against 1.95 / 2.60 / 3.72 in one pass, since primary and
    // shadow rays run with the registers of a frame without mirrors (80 against 125). The world
    // alone loses (1.30 against 1.24 ms; the mirror pass's long walks over the pool end the frame
    // alone), and so do 10,000 entities (8.72 against 8.16). lavapipe: not measured, one pass.
    return !onCpuDevice() && entityCount > 0 && entityCount <= kDeferMirrorsMaximumEntities;
}

void Renderer::setBeamTileScale(int scale)
{
    require(scale >= 0 && scale <= 16, "render: beam tile scale must be 0..16");
    beamTileScaleSetting_ = scale;
    // The GPUs' stretch round follows the scale (a rebuild only where it changes).
    if (!beamProofSet_ && defaultBeamProof() != beamProof_) buildBeamPipelines(defaultBeamProof());
}

Renderer::BeamProof Renderer::defaultBeamProof() const
{
    // The beam pass's time is its longest walk on a GPU, so there eight invocations share a tile, the
    // walk stops at the first set level-0 cell, and where a beam tile spans 2x2 raycast tiles one round
    // of eight 4-voxel stretches is proven at once after it (H100, 4K primary rays: 0.530 against
    // 0.542 ms; at 1920x1088, with 1x1 beam tiles, two rounds lost: 0.251 against 0.249). lavapipe
    // pays for the total work instead: one invocation per tile, proving up to 16 more cells in its walk.
    if (onCpuDevice()) return {16, 0, 1};
    return {0, beamTileScale() >= 2 ? 1 : 0, 8};
}

gpu::ComputePipeline& Renderer::raycastVariant(int flags, int bounces, bool entities, RaycastPass pass, TileSource tiles)
{
    bool predicated = predicatedWorldWalk_ >= 0 ? predicatedWorldWalk_ != 0 : !onCpuDevice();
    // Frames with entities and mirror bounces trace every ray through one traceScene call (raycast.comp).
    // Primary rays take their tile's entities before the world in the unrolled loop only (H100, 1,000
    // entities at 4K: shadows 2.82 ms with them first against 3.02 after the world; with a reflection,
    // through the one call site, 4.93 against 4.23). Measured again with the tile lists' entry bounds
    // (H100, 4K, shadows and a reflection, 1,000 entities): one call site 3.67 ms, with entities first
    // 3.72, the unrolled loop 3.89; 10 and 100 entities favour the unrolled loop (1.81 against 1.90 ms,
    // 2.40 against 2.55), 1,000 the one call site.
    bool singleTraceSite = entities && bounces > 0 && pass == RaycastPass::Whole && (singleTraceSite_ < 0 || singleTraceSite_ != 0);
    bool entitiesFirst = entitiesFirst_ >= 0 ? entitiesFirst_ != 0 : !singleTraceSite;
    bool lazyClimbs = predicated && (lazyClimbs_ >= 0 ? lazyClimbs_ != 0 : !onCpuDevice() && size_t(width_) * size_t(height_) >= kLazyClimbMinimumGpuPixels);
    // lavapipe runs a tile's invocations as SIMD vectors of eight (raycast.comp): 2x4 blocks take 7%
    // off its 640x360 primary frame (thesis scene 128^3, frames of both interleaved: median 30.9
    // against 33.1 ms on a busy VM).
    bool laneBlocks = laneBlocks_ >= 0 ? laneBlocks_ != 0 : onCpuDevice();
    uint32_t key = uint32_t(flags) | uint32_t(bounces) << 8 | uint32_t(entities) << 16 | uint32_t(predicated) << 17 | uint32_t(entitiesFirst) << 18 |
                   uint32_t(singleTraceSite) << 19 | uint32_t(pass) << 20 | uint32_t(lazyClimbs) << 22 | uint32_t(laneBlocks) << 23 |
                   uint32_t(tiles) << 24 | splatForm() << 26;
    for (auto& v : variants_)
        if (v.key == key) return v.pipeline;
    // Same descriptor layout as raycast_, so the descriptor sets made for raycast_ fit every variant.
    // Per-device choices measured in docs/benchmarks.md (see raycast.comp).
    uint32_t gpuDevice = onCpuDevice() ? 0u : 1u;
    variants_.push_back({key, gpu::ComputePipeline(context_, raycastDesc({uint32_t(flags), uint32_t(bounces), entities ? 1u : 0u, gpuDevice,
                                                                          1u - gpuDevice, predicated ? 1u : 0u, singleTraceSite ? 1u : 0u,
                                                                          entitiesFirst ? 1u : 0u, pass == RaycastPass::DeferMirrors ? 1u : 0u,
                                                                          pass == RaycastPass::Mirrors ? 1u : 0u, lazyClimbs ? 1u : 0u,
                                                                          laneBlocks ? 1u : 0u, uint32_t(tiles), splatForm()}))});
    return variants_.back().pipeline;
}

Renderer::Renderer(gpu::Context& context, int width, int height)
    : context_(context), width_(width), height_(height), timestamps_(context, 7)
{
    cpuDevice_ = context.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU && !envFlag("VOXEL_GPU_POLICY");
    require(width > 0 && height > 0 && width <= 16384 && height <= 16384,
            concat("render: image size ", width, "x", height, " out of range 1..16384"));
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
    buildBeamPipelines(defaultBeamProof());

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
    makeTileStarts();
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
    // The raycast's binding of the raster's depth, a texel until setSurfaceRaster(true) makes the image.
    gpu::ImageDesc noDepthDesc;
    noDepthDesc.format = VK_FORMAT_D32_SFLOAT;
    noDepthDesc.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    noDepthDesc.name = "no surface raster depth";
    splatDepth_ = gpu::Image(context, noDepthDesc);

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

void Renderer::setSurfaceSplat(bool splat) { surfaceSplat_ = splat ? 1 : 0; }

void Renderer::makeTileStarts()
{
    // The pyramid, the near end, then from the next even index the level-0 tiles' bins (voxel_types.h).
    size_t binTiles = size_t(splatLevels_[0].x) * size_t(splatLevels_[0].y);
    tileStarts_ = gpu::Buffer(context_, {(splatBinsFirst() + binTiles * size_t(2 * splatBinCapacity_)) * sizeof(uint32_t),
                                         VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryUsage::DeviceLocal,
                                         "surface splat tile starts"});
    for (auto& bound : sets_) {
        bound.set.bind(19, tileStarts_);
        bound.splatSet.bind(2, tileStarts_);
    }
}

void Renderer::setSplatBins(int capacity)
{
    require(capacity >= 0 && capacity <= SPLAT_MAX_BIN_CAPACITY, concat("render: splat bin capacity ", capacity, " is not in 0..", SPLAT_MAX_BIN_CAPACITY));
    if (capacity == splatBinCapacity_) return;
    splatBinCapacity_ = capacity;
    makeTileStarts();
}

void Renderer::setSurfaceRaster(bool raster)
{
    surfaceRaster_ = raster;
    if (!raster || splatDepthTarget_.handle() != VK_NULL_HANDLE) return;
    // The depth image (4 bytes a pixel) and the pipeline, made by the first call that turns it on.
    gpu::ImageDesc depthDesc;
    depthDesc.format = VK_FORMAT_D32_SFLOAT;
    depthDesc.extent = {uint32_t(width_), uint32_t(height_), 1};
    depthDesc.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    depthDesc.name = "surface raster depth";
    splatDepth_ = gpu::Image(context_, depthDesc);
    surfaceRasterPipeline_ = gpu::DepthPipeline(context_, {spirv_surface_raster,
                                                           {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                                           0,
                                                           VK_COMPARE_OP_GREATER,
                                                           "surface raster"});
    splatDepthTarget_ = gpu::DepthTarget(context_, surfaceRasterPipeline_, splatDepth_);
    for (auto& bound : sets_) bound.set.bind(20, splatDepth_);
}

void Renderer::setTileQueue(bool queue)
{
    bool was = tileQueueOn();
    tileQueue_ = queue ? 1 : 0;
    if (tileQueueOn() != was) buildBeamPipelines(beamProof_); // the beam pass fills the queue or not
}

void Renderer::setBeamProof(const BeamProof& proof)
{
    require(proof.refineCells >= 0 && proof.stretchRounds >= 0, "render: beam proof counts must be >= 0");
    require(proof.segments >= 1 && proof.segments <= 64 && (proof.segments & (proof.segments - 1)) == 0,
            "render: beam segments must be a power of two in 1..64");
    beamProofSet_ = true;
    buildBeamPipelines(proof);
}

void Renderer::buildBeamPipelines(const BeamProof& proof)
{
    beamProof_ = proof;
    for (uint32_t collect : {0u, 1u})
        beam_[collect] = gpu::ComputePipeline(context_, {spirv_beam,
                                                         {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                                          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                                          VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                                                         0,
                                                         "beam",
                                                         {collect, uint32_t(proof.segments), uint32_t(proof.refineCells),
                                                          uint32_t(proof.stretchRounds), tileQueueOn() ? 1u : 0u}});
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
    bound.set.bind(0, world.current()).bind(1, world.octreeCounts()).bind(2, params_).bind(3, world.palette())
        .bind(4, color_).bind(5, depth_).bind(6, heat_).bind(12, beams_)
        .bind(13, world.current()).bind(15, world.occupancyWords());
    if (entities)
        bound.set.bind(7, entities->records()).bind(8, entities->bvhNodes()).bind(9, entities->bvhEntities())
            .bind(10, entities->voxels()).bind(11, entities->counts());
    else
        for (uint32_t b = 7; b <= 11; ++b) bound.set.bind(b, noEntities_);
    bound.set.bind(17, mirrorRecords_.handle() != VK_NULL_HANDLE ? mirrorRecords_ : noEntities_);
    bound.set.bind(18, tileQueueBuffer_);
    bound.set.bind(19, tileStarts_).bind(20, splatDepth_);
    glm::ivec3 splatWordDims = world.occupancyLayout().wordDims(0);
    // The list packs a word's coordinates into 10 bits each (voxel_types.h): 16,384 voxels a side.
    require(glm::all(glm::lessThanEqual(splatWordDims, glm::ivec3(1024))), "render: world wider than 16384 voxels for the surface splat's word list");
    // The list's coordinates for every word of the world, the surface boxes (32 uints a word) for the
    // first splatBoxWords listed words; the later ones splat their occupied cells whole.
    size_t splatWordCount = size_t(splatWordDims.x) * size_t(splatWordDims.y) * size_t(splatWordDims.z);
    bound.splatBoxWords = splatBoxWordsSetting_ > 0 ? std::min(splatWordCount, splatBoxWordsSetting_)
                                                    : std::min(splatWordCount, std::max(kSplatBoxWordsAtLeast, splatWordCount / 4));
    bound.splatWords = gpu::Buffer(context_, {(SPLAT_WORDS_FIRST + splatWordCount + 32 * bound.splatBoxWords) * sizeof(uint32_t),
                                              VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                              gpu::MemoryUsage::DeviceLocal, "surface splat words"});
    bound.set.bind(21, bound.splatWords);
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
    int texels = sunMapTexel_ > 0.0f ? sunMapMaxTexels(world.size(), sunMapTexel_) : 1;
    bound.sunHeights = gpu::Buffer(context_, {size_t(texels) * size_t(texels) * sizeof(uint32_t)});
    bound.set.bind(16, bound.sunHeights);
    bound.sunSet = gpu::DescriptorSet(context_, sunFull_);
    bound.sunSet.bind(0, world.current()).bind(1, params_).bind(2, world.occupancyWords()).bind(3, bound.buildScratch).bind(4, bound.sunHeights);

    // Entity lists: the beam tiles' (sized for the finest, one raycast tile each), then the sun grid's.
    int sunCells = entities && sunMapTexel_ > 0.0f ? (texels + SUN_CELL_TEXELS - 1) / SUN_CELL_TEXELS : 0;
    bound.sunListsFirst = tileCount_ * TILE_LIST_INTS;
    bound.sceneLists = gpu::Buffer(context_, {(size_t(bound.sunListsFirst) + size_t(sunCells) * size_t(sunCells) * SUN_LIST_INTS) * sizeof(int32_t)});
    bound.set.bind(14, bound.sceneLists);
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
    StartPasses startPasses = settings.useOctree && settings.beam
                                  ? chooseStartPasses(onCpuDevice(), size_t(width_) * size_t(height_), hasEntities, surfaceSplat_, tileQueueOn())
                                  : StartPasses{};
    bool splat = startPasses.splat, beam = startPasses.beam;
    int flags = (settings.useOctree ? RENDER_FLAG_OCTREE : 0) | (settings.shadows ? RENDER_FLAG_SHADOWS : 0) | (beam ? RENDER_FLAG_BEAM : 0) |
                (splat ? RENDER_FLAG_SPLAT : 0);
    params.image = glm::ivec4(width_, height_, flags, std::clamp(settings.reflections, 0, 8));
    params.entities = entities ? glm::ivec4(int(entities->entityCount()), int(entities->bvhNodeCount()), -1, 0) : glm::ivec4(0, 0, -1, 0);
    int beamScale = beamTileScale();
    int beamTilesX = (width_ + RAYCAST_GROUP_X * beamScale - 1) / (RAYCAST_GROUP_X * beamScale);
    int beamTilesY = (height_ + RAYCAST_GROUP_Y * beamScale - 1) / (RAYCAST_GROUP_Y * beamScale);
    params.beam = glm::ivec4(beamScale, beamTilesX, beamTilesY, 0);
    params.splat = glm::ivec4(splat ? splatLevelCount_ : 0, splatNearEnd_, 0, splat && splatForm() == 2 ? splatBinCapacity_ : 0);
    for (int level = 0; level < splatLevelCount_; ++level) params.splatLevels[level] = splatLevels_[level];
    params.octree = world.octreeInfo();
    params.occupancy = world.occupancyInfo();
    // Shadow rays stop above the world's highest point in their sun height map texel (octree mode).
    bool sunMap = settings.useOctree && settings.shadows && sunMapTexel_ > 0.0f;
    if (sunMap) {
        SunMapFrame frame = sunMapFrame(world.size(), params.sunDirection, sunMapTexel_);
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
        const uint32_t header[SPLAT_WORDS_FIRST] = {0u, 1u, 1u, 0u, SPLAT_RASTER_VERTICES, 0u, 0u, 0u};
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
        // Every tile starts at +inf, the near end and the levels written at 0 and every bin empty
        // (~0); the previous frame's raycast read them, so the clear waits for it. The raster keeps
        // its bounds in its depth image, cleared by its pass.
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 0, nullptr);
        if (!surfaceRaster_) vkCmdFillBuffer(cmd, tileStarts_.handle(), 0, VkDeviceSize(splatNearEnd_) * sizeof(uint32_t), 0x7f800000u);
        vkCmdFillBuffer(cmd, tileStarts_.handle(), VkDeviceSize(splatNearEnd_) * sizeof(uint32_t), 2 * sizeof(uint32_t), 0u);
        if (params.splat.w > 0) vkCmdFillBuffer(cmd, tileStarts_.handle(), VkDeviceSize(splatBinsFirst()) * sizeof(uint32_t), VK_WHOLE_SIZE, ~0u);
        gpu::computeBarrier(cmd);
        if (surfaceRaster_) {
            if (sets.rasterSet.handle() == VK_NULL_HANDLE) {
                sets.rasterSet = gpu::DescriptorSet(context_, surfaceRasterPipeline_);
                sets.rasterSet.bind(0, params_).bind(1, sets.splatWords).bind(2, world.occupancyWords());
            }
            // The listed words' surface boxes, drawn (an instance per word, the count the list pass left).
            surfaceRasterPipeline_.begin(cmd, splatDepthTarget_, 0.0f, sets.rasterSet.handle());
            vkCmdDrawIndirect(cmd, sets.splatWords.handle(), 4 * sizeof(uint32_t), 1, 0);
            vkCmdEndRenderPass(cmd);
        } else {
            splat_.bind(cmd, sets.splatSet.handle());
            const glm::ivec4 noNearWords(0);
            splat_.pushConstants(cmd, &noNearWords, sizeof(noNearWords));
            vkCmdDispatchIndirect(cmd, sets.splatWords.handle(), 0);
        }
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
    bool queued = beam && tileQueueOn();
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
        uint32_t tilesPerGroup = 64u / uint32_t(beamProof_.segments);
        vkCmdDispatch(cmd, (uint32_t(beamTilesX * beamTilesY) + tilesPerGroup - 1) / tilesPerGroup, 1, 1);
        if (queued)
            gpu::indirectBarrier(cmd);
        else
            gpu::computeBarrier(cmd);
    }
    timestamps_.write(cmd, 3, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT); // after the raster's draw too
    lastStartPassesRan_ = beam || splat;
    bool deferred = deferMirrors(params.image.w, hasEntities ? entities->entityCount() : 0u);
    if (deferred && mirrorRecords_.handle() == VK_NULL_HANDLE) {
        // Allocated by the first frame that needs them; every set made before gets them too.
        mirrorRecords_ = gpu::Buffer(context_, {size_t(width_) * size_t(height_) * 4 * sizeof(uint32_t)});
        for (auto& bound : sets_) bound.set.bind(17, mirrorRecords_);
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
