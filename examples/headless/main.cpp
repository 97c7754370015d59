// The engine embedded in a program of its own, headless: load a scene, carve a crater into the
// world, let a frame pass, render it and write a PNG.
//     headless_example SCENE.json OUT.png
#include <cstdio>
#include <exception>

#include <voxel/engine.h>
#include <voxel/image.h>

int main(int argc, char** argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s SCENE.json OUT.png\n", argv[0]);
        return 2;
    }
    try {
        voxel::Engine engine;
        engine.loadScene(argv[1]);
        glm::vec3 centre = glm::vec3(engine.worldSize()) * glm::vec3(0.5f, 0.25f, 0.5f);
        engine.queueEdit({voxel::carveSphere(centre, float(engine.worldSize().x) / 6.0f)});
        engine.step();
        voxel::FrameTimings timings = engine.render();
        const voxel::RenderSettings& settings = engine.renderSettings();
        voxel::writePng(argv[2], settings.width, settings.height, engine.readColor());
        std::printf("%s: %dx%d on %s, %.2f ms GPU, %llu solid voxels\n", argv[2], settings.width, settings.height, engine.deviceName().c_str(),
                    timings.totalMs, static_cast<unsigned long long>(engine.worldSolidCount()));
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "headless_example: %s\n", e.what());
        return 1;
    }
}
