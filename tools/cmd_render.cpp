// `voxel render`: loads a scene, advances N frames (timed edits apply at their frame), renders the
// last frame and writes the colour image, and optionally depth (PFM) and the heat map.
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/log.h"
#include "edit/simulation.h"
#include "gpu/context.h"
#include "io/image_io.h"
#include "io/scene.h"
#include "io/scene_entities.h"
#include "io/scene_world.h"
#include "render/entity_systems.h"
#include "render/gpu_world.h"
#include "render/renderer.h"
#include "tools/commands.h"
#include "voxel/edit_command.h"

namespace voxel::tools {
namespace {

const char* kRenderUsage =
    "usage: voxel render SCENE.json --out image.png [--depth depth.pfm] [--heatmap heat.png]\n"
    "                    [--width W --height H] [--frames N] [--no-octree] [--median] [--device NAME]\n"
    "Renders the scene after N frames (default 1; edits with frame < N are applied) and writes a PNG.\n"
    "--depth writes the per-pixel ray distance to the first solid voxel (+inf on a miss) as PFM.\n";

} // namespace

int runRender(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kRenderUsage, stdout);
        return 0;
    }
    auto positional = checkArgs(args, {"--help", "--no-octree", "--median"},
                                {"--out", "--depth", "--heatmap", "--width", "--height", "--frames", "--device"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel render --help)");
    std::string out = flagValue(args, "--out");
    require(!out.empty(), "--out is required");

    Scene scene = loadScene(positional[0]);
    RenderSettings settings = sceneRenderSettings(scene);
    settings.width = flagInt(args, "--width", settings.width);
    settings.height = flagInt(args, "--height", settings.height);
    require(settings.width >= 1 && settings.width <= 16384, "--width: must be in 1..16384");
    require(settings.height >= 1 && settings.height <= 16384, "--height: must be in 1..16384");
    if (hasFlag(args, "--no-octree")) settings.useOctree = false;
    if (hasFlag(args, "--median")) settings.medianFilter = true;
    int frames = flagInt(args, "--frames", 1);
    require(frames >= 1 && frames <= 1000000, "--frames: must be in 1..1000000");

    gpu::ContextDesc contextDesc;
    contextDesc.device = flagValue(args, "--device");
    gpu::Context context(contextDesc);
    // Frames advance on the GPU: the edits of frame f (and one moving-voxel tick) before frame f's image.
    // Entity-targeted edits change the entity's own volume (exact CPU edit, re-uploaded with its counts).
    WorldSimulation simulation(context, scene);
    GpuEntityPool entityPool(context); // before the registry: it must outlive the entities' hooks
    Registry registry;
    spawnSceneEntities(scene, registry);
    connectEntityPool(registry, entityPool);
    simulation.attachEntities(&registry);
    for (int frame = 0; frame < frames; ++frame) simulation.advanceFrame();
    syncEntitiesToGpu(registry, entityPool);
    GpuWorld& gpuWorld = simulation.world();
    Renderer renderer(context, settings.width, settings.height);
    FrameTimings timings = renderer.render(gpuWorld, &entityPool, sceneCamera(scene), settings);
    logInfo("rendered ", settings.width, "x", settings.height, " in ", timings.totalMs, " ms GPU");

    writePng(out, settings.width, settings.height, renderer.readColor());
    if (std::string depth = flagValue(args, "--depth"); !depth.empty())
        writePfm(depth, settings.width, settings.height, renderer.readDepth());
    if (std::string heat = flagValue(args, "--heatmap"); !heat.empty())
        writePng(heat, settings.width, settings.height, heatmapImage(renderer.readHeat()));
    if (context.validationMessageCount() > 0)
        throw Error(concat(context.validationMessageCount(), " Vulkan validation message(s); see the log above"));
    return 0;
}

} // namespace voxel::tools
