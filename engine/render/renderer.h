// The frame's compute passes: raycast (primary, shadow and mirror rays, depth, heat), optional
// median filter, readbacks. Owns the per-resolution images; the world is passed in.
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

// The start passes of an octree frame (Renderer::record): the surface splat, the beam pass, both
// (the beam for entity lists or the tile queue) or neither.
struct StartPasses {
    bool splat = false, beam = false;
};
// Which ones a frame of `pixels` runs on a CPU driver (lavapipe) or a GPU, with or without entities,
// the splat forced on or off (forcedSplat 1, 0) or left to the device (-1), and the beam pass filling
// the tile queue or not. A pure function, so tests check the GPUs' choices on any machine.
StartPasses chooseStartPasses(bool cpuDevice, size_t pixels, bool entities, int forcedSplat, bool tileQueue);

// Surface boxes each level-0 tile of the splat keeps by default (Renderer::setSplatBins): none, the
// GPU measured loses more in the bins' pass than its rays gain (docs/benchmarks.md, session 18).
constexpr int kSplatBinCapacity = 0;

class Renderer {
public:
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

    // How the beam pass proves where a tile's primary rays may start (beam.comp): the level-0 cells
    // its walk may prove beyond the first set one, the rounds of parallel stretch proofs after the
    // walk, and the invocations that share a tile. Per-device and per-scale choices (defaultBeamProof),
    // settable so tests run every combination on one device.
    struct BeamProof {
        int refineCells = 0;   // kRefineCells
        int stretchRounds = 0; // kStretchRounds
        int segments = 8;      // kSegments: 1, 2, 4, ... 64
        bool operator==(const BeamProof&) const = default;
    };
    void setBeamProof(const BeamProof& proof);
    // Edge of a beam tile in raycast tiles (0: the per-device choice, see beamTileScale), settable so
    // tests run the GPUs' coarser tiles on lavapipe too.
    void setBeamTileScale(int scale);
    // Texel edge of the sun height map in voxels, 0: no map (shadow rays walk on to the volume's
    // edge). Call between frames: the per-world maps are reallocated.
    void setSunMapTexel(float texel);
    float sunMapTexel() const { return sunMapTexel_; }
    // Whether primary rays trace their tile's entities before the world (raycast.comp); settable so
    // tests run both orders on one device.
    void setEntitiesFirst(bool first);
    // The world walk's form (world_traversal.glsl): predicated on GPUs, indexed on lavapipe; settable
    // so tests run both on one device.
    void setPredicatedWorldWalk(bool predicated);
    // Whether the predicated world walk takes its lazy climbs (world_traversal.glsl): on GPUs from
    // 1.5 M pixels up; settable so tests run them at any size.
    void setLazyClimbs(bool lazy);
    // Whether the raycast maps each eight invocations of consecutive index to a 2x4 pixel block
    // instead of a row of the tile (raycast.comp): lavapipe's SIMD vectors; settable so tests run
    // both mappings on one device.
    void setLaneBlocks(bool blocks);
    // Whether frames with entities and mirror bounces trace all rays through one call site
    // (raycast.comp); settable so tests compare both loops.
    void setSingleTraceSite(bool single);
    // Whether frames with mirror bounces trace them in a pass of their own after primary and shadow
    // rays (raycast.comp); by default GPUs do for frames with entities (see deferMirrors), settable so
    // tests compare both on one device.
    void setDeferredMirrors(bool deferred);
    // Whether frames with the beam pass take their raycast tiles from a queue the beam pass fills
    // (voxel_types.h): tiles whose cone it proved empty skip the raycast shader for a sky pass. On by
    // default on lavapipe, whose masked branches make a tile of sky cost the whole shader; settable so
    // tests compare both on one device.
    void setTileQueue(bool queue);
    // Whether octree frames bound their primary rays' starts by the surface splat (surface_splat.comp)
    // instead of the beam pass, which then runs only for entity lists and the tile queue (its bound
    // still applies where it is the later). On by default on GPUs from 1.5 M pixels (below, frames
    // without entities run no start pass); settable so tests run both on one device, and the bench's
    // --start compares them, at any size.
    void setSurfaceSplat(bool splat);
    // Where the splat's bound is kept: per tile of its tile pyramid (surface_splat.comp; the default),
    // or per pixel, drawn by the rasterizer (surface_raster.vert): far fewer iterations (thesis camera,
    // 4K: 2.86 against 4.93 per pixel), but an H200 takes 4.55 ms for the frame against 0.42: Hopper
    // runs vertex work on two of its TPCs only (docs/benchmarks.md).
    void setSurfaceRaster(bool raster);
    // How many listed words keep their cells' surface boxes (0: the default, a quarter of the world's
    // words or at least 4,096); later words splat their occupied cells whole. For worlds bound after
    // the call; tests set it low to run that fallback.
    void setSplatBoxWords(size_t words) { splatBoxWordsSetting_ = words; }
    // How many of its nearest surface boxes each level-0 tile of the splat keeps (voxel_types.h's
    // bins), whose exact entries bound its rays' starts besides the tile's bound; 0: the tile's bound
    // alone, as on a device without 64-bit buffer atomics (0..SPLAT_MAX_BIN_CAPACITY). The per-pixel
    // bound of the raster in compute: thesis camera at 4K, 2.97 iterations per pixel with 8 boxes
    // against the tiles' 4.93, but on an H200 0.57 ms against 0.42 (the bins' pass 0.21 ms against
    // 0.04), so off by default. The bins take capacity / 4 bytes a pixel.
    void setSplatBins(int capacity);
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
    // Raycast pipeline variants by (flags, bounces, entities present), built on first use.
    struct RaycastVariant {
        uint32_t key;
        gpu::ComputePipeline pipeline;
    };
    // A frame's raycast in one pass, or the main pass that defers mirror rays and the mirror pass.
    enum class RaycastPass : uint32_t { Whole, DeferMirrors, Mirrors };
    // Where a pass takes its tiles: the whole grid, or the tile queue's trace or sky tiles (kTileQueue).
    enum class TileSource : uint32_t { Grid, QueuedTrace, QueuedSky };
    gpu::ComputePipeline& raycastVariant(int flags, int bounces, bool entities, RaycastPass pass, TileSource tiles);
    bool tileQueueOn() const { return tileQueue_ >= 0 ? tileQueue_ != 0 : onCpuDevice(); }
    bool deferMirrors(int bounces, uint32_t entityCount) const;
    BeamProof beamProof_;
    bool beamProofSet_ = false; // by setBeamProof; otherwise the per-device and per-scale default
    BeamProof defaultBeamProof() const;
    void buildBeamPipelines(const BeamProof& proof);
    int beamTileScale() const;
    int beamTileScaleSetting_ = 0;
    int predicatedWorldWalk_ = -1; // -1: the per-device choice
    int lazyClimbs_ = -1;          // -1: the per-device and per-size choice
    int laneBlocks_ = -1;          // -1: the per-device choice
    float sunMapTexel_ = 2.0f;
    int entitiesFirst_ = -1;      // -1: the default
    int singleTraceSite_ = -1;    // -1: the default
    int deferredMirrors_ = -1;    // -1: the per-device choice
    int tileQueue_ = -1;          // -1: the per-device choice
    int surfaceSplat_ = -1;       // -1: the per-device choice
    bool surfaceRaster_ = false;  // the splat's bound per pixel from the surface raster, else per tile
    size_t splatBoxWordsSetting_ = 0; // 0: the default
    int splatBinCapacity_ = kSplatBinCapacity;
    // The surface splat's tile pyramid (voxel_types.h) for this image size, and its tiles.
    glm::ivec4 splatLevels_[SPLAT_MAX_LEVELS] = {};
    int splatLevelCount_ = 0;
    int splatNearEnd_ = 0; // tileStarts_ index of the near end (voxel_types.h)
    gpu::Buffer tileStarts_;
    void makeTileStarts(); // for the image size and bin capacity
    size_t splatBinsFirst() const { return size_t(SPLAT_BINS_FIRST(splatNearEnd_)); } // in uints
    // raycast.comp's kSplatForm: 0 tiles, 1 the raster, 2 tiles and bins.
    uint32_t splatForm() const { return surfaceRaster_ ? 1u : splatBinCapacity_ > 0 && context_.bufferInt64Atomics() ? 2u : 0u; }
    // The surface raster (surface_raster.vert): its reversed depth image (a texel until the raster is
    // turned on) and what draws into it.
    gpu::Image splatDepth_;
    gpu::DepthPipeline surfaceRasterPipeline_;
    gpu::DepthTarget splatDepthTarget_;
    gpu::Buffer tileQueueBuffer_; // the tile queue (voxel_types.h), sized for every raycast tile
    gpu::Buffer mirrorRecords_;   // a MirrorRecord per pixel, allocated by the first frame deferring mirrors
    // lavapipe and other CPU drivers: the per-device choices in raycast.comp and the beam pass.
    // VOXEL_GPU_POLICY=1 makes a CPU driver take the GPUs' choices, so that lavapipe counts the
    // iterations a GPU's frame takes (docs/benchmarks.md).
    bool onCpuDevice() const { return cpuDevice_; }
    bool cpuDevice_ = false;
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
        gpu::DescriptorSet set, beamSet, pyramidSet, splatSet, rasterSet;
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
        // The surface splat's words with a surface voxel and their surface boxes (voxel_types.h), and
        // the version they are of.
        gpu::Buffer splatWords;
        size_t splatBoxWords = 0; // listed words with room for their surface boxes
        uint64_t splatWordsVersion = 0;
        glm::vec3 sunDirection{0.0f}; // (a new texel edge drops the sets, see setSunMapTexel)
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
