// The frame's compute passes: start passes, raycast (primary, shadow and mirror rays, depth, heat),
// optional median filter, readbacks, drawn as a RenderPolicy says (the measured choices per device
// and image size). Owns the per-resolution images; the world is passed in.
#pragma once
#include <deque>
#include <vector>

#include "gpu/resources.h"
#include "grid/camera.h"
#include "world/gpu_entities.h"
#include "world/gpu_world.h"

namespace voxel {

// Where the sun height map (voxel_types.h) of a world of `size` lies for one sun direction: its axes,
// scaled to texels of `texel` voxels, and its depth origin (below every voxel, so heights are positive).
struct SunMapFrame {
    glm::vec4 axisU{0.0f}, axisV{0.0f}; // RenderParams.sunAxisU, sunAxisV
    glm::ivec2 texels{0};
    float depthOrigin = 0.0f;
};
SunMapFrame sunMapFrame(glm::ivec3 size, glm::vec3 sunDirection, float texel);

// How the beam pass proves where a tile's primary rays may start (beam.comp's specialization
// constants).
struct BeamProof {
    int refineCells = 0;   // kRefineCells: level-0 cells its walk may prove beyond the first set one
    int stretchRounds = 0; // kStretchRounds: rounds of parallel stretch proofs after the walk
    int segments = 8;      // kSegments: invocations that share a tile, a power of two in 1..64
    bool operator==(const BeamProof&) const = default;
};

// Every choice of how the renderer draws a frame that leaves the frame as it is: which start passes
// bound the primary rays, how the shaders are compiled, which rays share a pass. The best choice
// differs between CPU drivers (lavapipe) and GPUs and with the image size; defaultRenderPolicy gives
// the measured ones (each field says why; the measurements are in docs/benchmark-history.md), and
// tests set the fields to run every path on one device. Every policy gives the same image (lazy climbs
// answer to the CPU reference rather than bit for bit: docs/architecture.md). A policy made as
// RenderPolicy{} holds lavapipe's choices.
struct RenderPolicy {
    // The start passes of octree frames (RenderSettings::beam; per frame, startPasses below).
    // The surface splat (surface_splat.comp) bounds the primary rays' starts. GPUs from 1.5 M pixels:
    // below, its fixed cost is more than it saves. lavapipe never: the beam pass gains more there.
    bool surfaceSplat = false;
    // Frames without entities run the beam pass (beam.comp) for the rays' starts, or, where the
    // splat runs too, only to fill the tile queue. lavapipe, which pays for work rather than latency,
    // at every size; GPUs never (below 1.5 M pixels no start pass pays for itself, above the splat).
    bool beamPass = true;
    // Frames with entities run the beam pass, which also lists each tile's entities. lavapipe at
    // every size; GPUs from 500 K pixels (below, it cost more than it saved).
    bool entityBeamPass = true;
    // The beam pass sorts the raycast tiles into traced and sky tiles (voxel_types.h), and the sky
    // ones skip the raycast shader. lavapipe, whose masked branches make a tile of sky cost the whole
    // shader; GPUs branch over it and measured the queue slower from 1088x720 up.
    bool tileQueue = true;
    // The beam pass's proof (defaultBeamProof): a GPU's pass lasts as long as its longest walk,
    // lavapipe's as its total work.
    BeamProof beamProof{16, 0, 1};
    // Edge of a beam tile in raycast tiles (1..16). GPUs: about the angle of eight pixels at 1080
    // rows (the pass costs what its tiles cost, the start it proves depends on the cone's width in
    // voxels); lavapipe 1, as it pays for the pixels' iterations.
    int beamTileScale = 1;

    // The raycast's compiled forms (raycast.comp's specialization constants).
    // The occupancy level table in shared memory (GPUs); lavapipe runs a workgroup barrier as a
    // switch between coroutines, which costs more than the uniform reads it saves.
    bool sharedLevelTable = false;
    // Voxels read as a storage image (lavapipe: cheaper there than its texel fetches); GPUs read
    // through the texture path.
    bool storageVoxelReads = true;
    // The world walk's predicated form (world_traversal.glsl; GPUs), else the indexed one (lavapipe,
    // where the predicated form's extra work is not hidden).
    bool predicatedWorldWalk = false;
    // The predicated walk's lazy climbs (world_traversal.glsl): GPUs from 1.5 M pixels; below, where
    // a frame is a wave or two of workgroups, their extra loads cost more than they save. (They
    // answer to the CPU reference, not bit for bit to the other walks.)
    bool lazyClimbs = false;
    // Each eight invocations of consecutive index take a 2x4 pixel block of the tile instead of a
    // row: lavapipe runs them as one SIMD vector, which lasts as long as its longest walk, and a
    // compact block's walks are more alike. A GPU's warp covers the same 8x4 pixels either way.
    bool laneBlocks = true;
    // Frames with entities and mirror bounces trace every ray through one call of traceScene, so the
    // BVH walk and the entity DDA are inlined once: faster on GPUs with many entities.
    bool singleTraceSite = true;
    // Primary rays trace their tile's entities before the world walk: in frames that unroll the
    // bounce loop, and (measured slower there) in those through the single trace site.
    bool entitiesFirst = true;
    bool entitiesFirstAtSingleTraceSite = false;
    // Frames with mirror bounces and an entity count in [min, max] trace the mirror rays in a pass of
    // their own, so that primary and shadow rays run with the registers of a frame without mirrors.
    // GPUs 1..4,096 (the world alone and 10,000 entities measured slower); lavapipe none (max -1,
    // not measured).
    int deferMirrorsMinEntities = 1;
    int deferMirrorsMaxEntities = -1;

    // Texel edge of the sun height map in voxels (0.5..64), 0: no map (shadow rays walk on to the
    // volume's edge). 2: 4-voxel texels measured slower with shadows for little memory saved.
    float sunMapTexel = 2.0f;
    // Listed words the splat keeps surface boxes for (voxel_types.h); later words splat their occupied
    // cells whole. 0: a quarter of the world's words, at least 4,096 (all of a world up to 256^3).
    size_t splatBoxWords = 0;
};

// The measured choices for a CPU driver (lavapipe) or a GPU and an image of width x height. A pure
// function, so tests check the GPUs' choices on any machine.
RenderPolicy defaultRenderPolicy(bool cpuDevice, int width, int height);
// The beam pass's proof for a device and a beam tile scale: on a GPU eight invocations share a tile,
// the walk stops at the first set level-0 cell, and where a beam tile spans 2x2 raycast tiles or more
// a round of eight stretch proofs follows it; lavapipe proves up to 16 more cells in its walk.
BeamProof defaultBeamProof(bool cpuDevice, int beamTileScale);
// Whether `context`'s device takes the CPU drivers' policy: a CPU device (lavapipe) unless the
// environment sets VOXEL_GPU_POLICY, which makes it take the GPUs' choices, so that its heat map
// counts the iterations of a GPU's frame (docs/benchmarks.md).
bool cpuDevicePolicy(const gpu::Context& context);
// The measured choices for `context`'s device: defaultRenderPolicy(cpuDevicePolicy(context), ...).
RenderPolicy defaultRenderPolicy(const gpu::Context& context, int width, int height);

// The start passes of one octree frame: the surface splat, the beam pass, both (the beam for entity
// lists or the tile queue) or neither.
struct StartPasses {
    bool splat = false, beam = false;
    bool operator==(const StartPasses&) const = default;
};
StartPasses startPasses(const RenderPolicy& policy, bool entities);
// Whether a frame with `bounces` mirror bounces and `entityCount` entities defers its mirror rays.
bool defersMirrors(const RenderPolicy& policy, int bounces, uint32_t entityCount);

class Renderer {
public:
    Renderer(gpu::Context& context, int width, int height, const RenderPolicy& policy);
    // With the device's measured choices, defaultRenderPolicy(context, width, height).
    Renderer(gpu::Context& context, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }

    // Records the frame into cmd (timestamps included): the world's current volume and, when given,
    // the committed entities of the pool.
    void record(VkCommandBuffer cmd, GpuWorld& world, const GpuEntityPool* entities, const Camera& camera, const RenderSettings& settings);
    // Records, submits and waits; returns GPU timings from timestamps.
    FrameTimings render(GpuWorld& world, const Camera& camera, const RenderSettings& settings) { return render(world, nullptr, camera, settings); }
    FrameTimings render(GpuWorld& world, const GpuEntityPool* entities, const Camera& camera, const RenderSettings& settings);
    FrameTimings lastTimings() const;

    std::vector<uint8_t> readColor();  // RGBA8, top row first
    std::vector<float> readDepth();    // ray distance per pixel, +inf on a miss, top row first
    std::vector<uint32_t> readHeat();  // traversal iterations per pixel

    gpu::Image& colorImage() { return settingsMedian_ ? filtered_ : color_; }

    // The choices it was made with.
    const RenderPolicy& policy() const { return policy_; }
    // The last frame's queue: how many raycast tiles it traced and how many it filled as sky; {0, 0}
    // for a frame without one. (Reads the GPU's queue back.)
    glm::uvec2 readTileQueueCounts() const;

    // Device bytes of what the renderer derives from a world it has drawn (beam pyramid, sun height
    // map, their build scratch, the surface splat's word list); per-image buffers and entity lists
    // not included.
    size_t worldStructureBytes(const GpuWorld& world) const;

    // Driver statistics of the raycast variant the last frame used (see gpu::ContextDesc).
    std::string lastRaycastStatistics() const { return lastVariant_ ? lastVariant_->statistics() : std::string(); }

private:
    struct BoundSet;
    BoundSet& setsFor(GpuWorld& world, const GpuEntityPool* entities);

    gpu::Context& context_;
    int width_, height_;
    gpu::Image color_, filtered_;
    gpu::Buffer depth_, heat_, params_;
    gpu::Buffer noEntities_; // bound to the entity slots when a frame has no entity pool
    gpu::Buffer beams_;        // BeamStart per beam tile (sized for the finest, one raycast tile each)
    int tileCount_ = 0;        // raycast tiles: the most beam tiles a frame has
    // Raycast pipeline variants by (flags, bounces, entities present, pass, tiles), built on first use.
    struct RaycastVariant {
        uint32_t key;
        gpu::ComputePipeline pipeline;
    };
    // A frame's raycast in one pass, or the main pass that defers mirror rays and the mirror pass.
    enum class RaycastPass : uint32_t { Whole, DeferMirrors, Mirrors };
    // Where a pass takes its tiles: the whole grid, or the tile queue's trace or sky tiles (kTileQueue).
    enum class TileSource : uint32_t { Grid, QueuedTrace, QueuedSky };
    gpu::ComputePipeline& raycastVariant(int flags, int bounces, bool entities, RaycastPass pass, TileSource tiles);
    RenderPolicy policy_;
    // The surface splat's tile pyramid (voxel_types.h) for this image size, and its tiles.
    glm::ivec4 splatLevels_[SPLAT_MAX_LEVELS] = {};
    int splatLevelCount_ = 0;
    int splatNearEnd_ = 0; // tileStarts_ index of the near end (voxel_types.h)
    gpu::Buffer tileStarts_;
    gpu::Buffer tileQueueBuffer_; // the tile queue (voxel_types.h), sized for every raycast tile
    gpu::Buffer mirrorRecords_;   // a MirrorRecord per pixel, allocated by the first frame deferring mirrors
    std::deque<RaycastVariant> variants_; // a deque: lastVariant_ points into it while variants are added
    gpu::ComputePipeline raycast_, median_, splatList_, splat_, splatNear_, beamOccupancy_, beamDilation_, sunFull_, sunHeights_, sunEntities_;
    gpu::ComputePipeline beam_[2]; // without, with the per-tile entity lists
    gpu::DescriptorSet medianSet_;
    // Descriptor sets per (world, current volume image, entity pool), keyed by the world's and the
    // pool's serials (an object made after one is destroyed may take its address).
    struct BoundSet {
        uint64_t world = 0;
        const gpu::Image* volume = nullptr; // which of the world's two images is current
        uint64_t entities = 0;              // 0: no pool
        uint64_t lastUsed = 0;              // setUses_ when a frame last took it
        gpu::DescriptorSet set, beamSet, pyramidSet, splatSet;
        // The beam pass's dilated bit pyramid of this world (BeamPyramid in voxel_types.h).
        gpu::BeamPyramid pyramid{};
        gpu::Buffer pyramidInfo, pyramidBits;
        gpu::Buffer buildScratch; // the beam pyramid's occupancy rows, the sun map's full cells
        uint64_t pyramidVersion = 0; // GpuWorld::version() the pyramid was built from
        // Entity lists: per beam tile (the entities its cone meets, TILE_LIST_INTS ints each), then
        // from sunListsFirst per sun grid cell (SUN_LIST_INTS each; voxel_types.h).
        gpu::Buffer sceneLists;
        int sunListsFirst = 0;
        gpu::DescriptorSet sunEntitySet;
        // The sun height map of this world and what it was built from.
        gpu::Buffer sunHeights;
        gpu::DescriptorSet sunSet;
        uint64_t sunVersion = 0;
        glm::vec3 sunDirection{0.0f};
        // The surface splat's words with a surface voxel and their surface boxes (voxel_types.h), and
        // the version they are of.
        gpu::Buffer splatWords;
        size_t splatBoxWords = 0; // listed words with room for their surface boxes
        uint64_t splatWordsVersion = 0;
    };
    std::vector<BoundSet> sets_;
    static constexpr size_t kMaxBoundSets = 8; // two per world (its current image alternates) and pool
    uint64_t setUses_ = 0;
    gpu::TimestampQueries timestamps_;
    bool settingsMedian_ = false;
    const gpu::ComputePipeline* lastVariant_ = nullptr;
    bool lastStartPassesRan_ = false; // the surface splat or the beam pass
    bool lastRebuilt_ = false;
    bool lastDeferred_ = false;
    bool lastQueued_ = false;
};

// Host-side heat map colouring: iterations scaled by `scale` (0: by the image's maximum) through a
// black-red-yellow-white ramp, as in thesis figure 5.3.
std::vector<uint8_t> heatmapImage(const std::vector<uint32_t>& heat, uint32_t scale = 0);

} // namespace voxel
