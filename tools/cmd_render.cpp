// `voxel render`: loads a scene, advances N frames (timed edits apply at their frame), renders the
// world after the last one (or after every K-th, an image sequence) and writes the colour image, and
// optionally depth (PFM) and the heat map, all or none.
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/log.h"
#include "voxel/engine.h"
#include "voxel/image.h"
#include "tools/commands.h"
#include "tools/outputs.h"
#include "tools/outputs.h"

namespace voxel::tools {
namespace {

const char* kRenderUsage =
    "usage: voxel render SCENE.json --out image.png [--depth depth.pfm] [--heatmap heat.png]\n"
    "                    [--width W --height H] [--frames N [--every K]] [--no-octree] [--median] [--device NAME]\n"
    "Renders the world after N frames (N >= 0, default 1) and writes a PNG: the scene's edits with\n"
    "frame < N have applied (frame 0's in the first frame), so --frames 0 shows the world before any\n"
    "timed edit.\n"
    "--depth writes the per-pixel ray distance to the first solid voxel (+inf on a miss) as PFM.\n"
    "--heatmap writes the traversal steps per pixel as a PNG.\n"
    "--every K renders an image sequence of one run: after K, 2K, ... N frames (N a multiple of K).\n"
    "        Each output name then holds its frame number printf-style: --out frame_%04d.png writes\n"
    "        frame_0002.png, frame_0004.png, ...; --depth and --heatmap the same. Write %% for a '%'.\n"
    "All outputs are checked before rendering and written all or none. On success one line on stdout\n"
    "gives the size, the frames, the GPU time and the files written.\n";

// The files of one image: the frame it shows and its output names (empty: not asked for).
struct ImageFiles {
    int frame = 0;
    std::string color, depth, heat;
};

// One kind of output for the summary line: "a.png", or "frame_0002.png ... frame_0010.png" for a
// sequence, after a comma unless it is the colour image.
std::string fileList(const std::vector<ImageFiles>& images, std::string ImageFiles::*name)
{
    const std::string& first = images.front().*name;
    if (first.empty()) return "";
    const std::string separator = name == &ImageFiles::color ? "" : ", ";
    return images.size() == 1 ? separator + first : concat(separator, first, " ... ", images.back().*name);
}

} // namespace

int runRender(const Args& args)
{
    if (hasFlag(args, "--help")) {
        std::fputs(kRenderUsage, stdout);
        return 0;
    }
    auto positional = checkArgs(args, {"--help", "--no-octree", "--median"},
                                {"--out", "--depth", "--heatmap", "--width", "--height", "--frames", "--every", "--device"});
    require(positional.size() == 1, "expected exactly one scene file (see voxel render --help)");
    const std::string out = flagValue(args, "--out");
    require(!out.empty(), "--out is required");
    const std::string depth = flagValue(args, "--depth"), heat = flagValue(args, "--heatmap");
    const int frames = flagInt(args, "--frames", 1);
    require(frames >= 0 && frames <= 1000000, "--frames: must be in 0..1000000");

    // Which frames get images, and every output name, before any work.
    const bool sequence = hasFlag(args, "--every");
    std::vector<int> imageFrames;
    if (sequence) {
        const int every = flagInt(args, "--every", 1);
        require(every >= 1, "--every: must be at least 1");
        require(every <= frames, concat("--every ", every, ": more than --frames ", frames, ", so no image would be written"));
        require(frames % every == 0, concat("--frames ", frames, " is not a multiple of --every ", every));
        for (int frame = every; frame <= frames; frame += every) imageFrames.push_back(frame);
    } else {
        imageFrames.push_back(frames);
    }
    for (const auto& [flag, name] : {std::pair{"--out", out}, std::pair{"--depth", depth}, std::pair{"--heatmap", heat}}) {
        if (name.empty()) continue;
        const bool numbered = frameNumbered(flag, name);
        require(numbered || !sequence, concat(flag, " ", name, ": --every writes one file per image: put its frame number in the name, e.g. frame_%04d",
                                              std::filesystem::path(name).extension().string()));
    }
    OutputFiles outputs;
    outputs.addInput(positional[0]);
    std::vector<ImageFiles> images;
    for (int frame : imageFrames) {
        ImageFiles image{frame, formatFrame(out, frame), depth.empty() ? "" : formatFrame(depth, frame), heat.empty() ? "" : formatFrame(heat, frame)};
        outputs.add("--out", image.color, ".png");
        if (!image.depth.empty()) outputs.add("--depth", image.depth, ".pfm");
        if (!image.heat.empty()) outputs.add("--heatmap", image.heat, ".png");
        images.push_back(image);
    }

    Engine engine(EngineDesc{flagValue(args, "--device")});
    engine.loadScene(positional[0]);
    RenderSettings settings = engine.renderSettings();
    settings.width = flagInt(args, "--width", settings.width);
    settings.height = flagInt(args, "--height", settings.height);
    require(settings.width >= 1 && settings.width <= 16384, "--width: must be in 1..16384");
    require(settings.height >= 1 && settings.height <= 16384, "--height: must be in 1..16384");
    if (hasFlag(args, "--no-octree")) settings.useOctree = false;
    if (hasFlag(args, "--median")) settings.medianFilter = true;
    engine.setRenderSettings(settings);
    double gpuMs = 0.0;
    auto renderImage = [&](const ImageFiles& image) {
        gpuMs += engine.render().totalMs;
        outputs.stage(image.color, encodePng(settings.width, settings.height, engine.readColor(), image.color));
        if (!image.depth.empty()) outputs.stage(image.depth, encodePfm(settings.width, settings.height, engine.readDepth(), image.depth));
        if (!image.heat.empty()) outputs.stage(image.heat, encodePng(settings.width, settings.height, engine.heatImage(), image.heat));
    };
    // Frame f's timed edits (and one moving-voxel tick) come before frame f's image.
    size_t next = 0;
    if (images[next].frame == 0) renderImage(images[next++]);
    for (int frame = 1; frame <= frames; ++frame) {
        engine.step();
        if (next < images.size() && images[next].frame == frame) renderImage(images[next++]);
    }
    requireNoValidationMessages(engine);
    outputs.commit();

    const std::string what = sequence ? concat(images.size(), images.size() == 1 ? " image" : " images", " of ", settings.width, "x", settings.height,
                                               " after frames ", images.front().frame, " to ", frames, " every ", images.front().frame)
                                      : concat(settings.width, "x", settings.height, " after ", frames, frames == 1 ? " frame" : " frames");
    std::printf("rendered %s in %.3f ms GPU: %s%s%s\n", what.c_str(), gpuMs, fileList(images, &ImageFiles::color).c_str(),
                fileList(images, &ImageFiles::depth).c_str(), fileList(images, &ImageFiles::heat).c_str());
    return 0;
}

} // namespace voxel::tools
