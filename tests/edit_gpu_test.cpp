// GPU edit pass against the CPU reference: random sequences of thousands of overlapping edits of
// every op (some reaching outside the volume), applied in batches; afterwards the volume equals the
// CPU applyEdit sequence, both volume images agree, and every octree count read back from the GPU
// equals a recount from the voxels. Also the exact double arithmetic the pass uses at sphere and
// capsule boundaries, region uploads, and WorldSimulation's timed edits.
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/log.h"
#include "edit/edit_queue.h"
#include "edit/falling_voxels.h"
#include "edit/gpu_edit_support.h"
#include "edit/gpu_editor.h"
#include "edit/picker.h"
#include "edit/simulation.h"
#include "io/scene_entities.h"
#include "grid/components.h"
#include "api/scene_simulation.h"
#include "cli_test_support.h"
#include "gpu_test_support.h"
#include "world/gpu_world.h"
#include "shaders/edit_double_check_comp.h"
#include "grid/count_octree.h"
#include "grid/edit_command.h"
#include "grid/occupancy_pyramid.h"

namespace voxel {
namespace {

using test::GpuTest;

EditCommand randomEdit(std::mt19937& rng, glm::ivec3 size, bool nasty)
{
    std::uniform_int_distribution<int> opDist(0, 7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    auto randomPoint = [&](float margin) {
        return glm::vec3((u(rng) * (1.0f + 2.0f * margin) - margin) * float(size.x), (u(rng) * (1.0f + 2.0f * margin) - margin) * float(size.y),
                         (u(rng) * (1.0f + 2.0f * margin) - margin) * float(size.z));
    };
    // Boundary cases: centres on voxel centres, corners and faces with integer or root-of-integer
    // radii, where many voxel centres lie exactly on (or within an ulp of) the surface.
    auto nastyPoint = [&]() {
        glm::vec3 p = glm::floor(randomPoint(0.1f));
        std::uniform_int_distribution<int> offsetKind(0, 3);
        for (int a = 0; a < 3; ++a) {
            int k = offsetKind(rng);
            p[a] += k == 0 ? 0.5f : (k == 1 ? 0.0f : (k == 2 ? 0.25f : 0.1f));
        }
        return p;
    };
    auto nastyRadius = [&]() {
        std::uniform_int_distribution<int> n(1, 120);
        int k = n(rng);
        switch (n(rng) % 3) {
        case 0: return float(k % 12);
        case 1: return std::sqrt(float(k));
        default: return std::nextafter(std::sqrt(float(k)), (n(rng) % 2) ? 100.0f : 0.0f);
        }
    };
    EditCommand e;
    e.op = EditOp(opDist(rng));
    std::uniform_int_distribution<int> materialDist(1, 9);
    e.material = MaterialId(materialDist(rng));
    switch (e.op) {
    case EditOp::SetVoxel: {
        glm::vec3 p = randomPoint(0.05f);
        e.at = glm::ivec3(glm::floor(p));
        if (u(rng) < 0.2f) e.material = kEmpty;
        break;
    }
    case EditOp::FillBox:
    case EditOp::CarveBox: {
        glm::ivec3 a(glm::floor(randomPoint(0.2f)));
        glm::ivec3 ext(1 + int(u(rng) * 14), 1 + int(u(rng) * 14), 1 + int(u(rng) * 14));
        e.min = a;
        e.max = a + ext;
        if (u(rng) < 0.05f) std::swap(e.min, e.max); // empty box
        break;
    }
    case EditOp::FillSphere:
    case EditOp::CarveSphere:
    case EditOp::Paint:
        e.center = nasty ? nastyPoint() : randomPoint(0.15f);
        e.radius = nasty ? nastyRadius() : u(rng) * 9.0f;
        break;
    case EditOp::FillCapsule:
    case EditOp::CarveCapsule:
        e.from = nasty ? nastyPoint() : randomPoint(0.15f);
        e.to = u(rng) < 0.1f ? e.from : (nasty ? nastyPoint() : e.from + (randomPoint(0.0f) - glm::vec3(size) * 0.5f) * 0.4f);
        e.radius = nasty ? nastyRadius() * 0.5f : u(rng) * 5.0f;
        break;
    }
    if (!nasty && u(rng) < 0.01f) e.radius = -1.0f; // covers nothing
    return e;
}

VoxelVolume downloadNext(GpuWorld& world)
{
    VoxelVolume v(world.size());
    world.next().download(v.data().data(), v.data().size());
    return v;
}

size_t firstVoxelMismatch(const VoxelVolume& a, const VoxelVolume& b)
{
    for (size_t i = 0; i < a.data().size(); ++i)
        if (a.data()[i] != b.data()[i]) return i;
    return size_t(-1);
}

void expectWorldMatches(GpuWorld& world, const VoxelVolume& reference, const std::string& where)
{
    VoxelVolume gpu = world.downloadVolume();
    size_t bad = firstVoxelMismatch(gpu, reference);
    ASSERT_EQ(bad, size_t(-1)) << where << ": voxel " << bad << " gpu " << int(gpu.data()[bad]) << " cpu " << int(reference.data()[bad]);
    if (world.doubleBuffered()) {
        EXPECT_EQ(firstVoxelMismatch(downloadNext(world), gpu), size_t(-1)) << where << ": old and new volumes differ";
    }
    CountOctree recount(world.size(), world.layout().leafSize());
    recount.build(gpu);
    std::vector<uint32_t> counts = world.downloadCounts();
    EXPECT_EQ(firstCountMismatch(counts, recount.counts()), -1) << where << ": octree count differs from a recount";
    // The occupancy pyramid follows: the edits marked the voxels changed, so this rebuilds it (a
    // missed mark leaves the pyramid of the voxels of the previous check).
    world.context().submitAndWait([&](VkCommandBuffer cmd) { world.recordOccupancyUpdate(cmd); });
    EXPECT_TRUE(world.downloadOccupancy() == buildOccupancyPyramid(gpu)) << where << ": occupancy pyramid differs from a rebuild";
}

void runRandomSequence(gpu::Context& context, glm::ivec3 size, int leaf, int edits, bool nasty, bool forceExact, uint32_t seed)
{
    std::mt19937 rng(seed);
    VoxelVolume reference(size);
    for (int i = 0; i < 6; ++i) applyEdit(reference, randomEdit(rng, size, false)); // a non-empty start
    GpuWorld world(context, {size, leaf, true});
    world.upload(reference);
    GpuEditor editor(context, world);
    editor.setForceExact(forceExact);
    std::uniform_int_distribution<int> batchSize(1, 300);
    int done = 0, batches = 0;
    while (done < edits) {
        int n = std::min(edits - done, batchSize(rng));
        std::vector<EditCommand> batch;
        int64_t delta = 0;
        for (int i = 0; i < n; ++i) {
            batch.push_back(randomEdit(rng, size, nasty));
            delta += applyEdit(reference, batch.back());
        }
        EditStats stats = editor.apply(batch);
        EXPECT_EQ(stats.solidDelta(), delta) << "batch " << batches;
        done += n;
        if (++batches % 4 == 0 || done == edits) expectWorldMatches(world, reference, concat("after ", done, " edits"));
        if (::testing::Test::HasFatalFailure()) return;
    }
    EXPECT_EQ(uint64_t(world.downloadCounts().back()), reference.solidCount());
}

TEST_F(GpuTest, EditSequencesMatchCpuReferenceAndCountsStayExact)
{
    runRandomSequence(context(), {61, 64, 67}, 8, 3000, false, false, 11);
}

TEST_F(GpuTest, EditSequencesKeepEveryLeafSizeExact)
{
    runRandomSequence(context(), {40, 33, 48}, 1, 600, false, false, 12);
    runRandomSequence(context(), {40, 33, 48}, 4, 600, false, false, 13);
    runRandomSequence(context(), {40, 33, 48}, 16, 600, false, false, 14);
}

TEST_F(GpuTest, BoundaryCasesMatchCpuReference)
{
    // Centres and radii where voxel centres lie on the surface: the float pre-test must hand these
    // to the exact path, and the exact path must agree with the CPU's doubles.
    runRandomSequence(context(), {48, 40, 44}, 8, 1500, true, false, 21);
}

TEST_F(GpuTest, ExactPathAloneMatchesCpuReference)
{
    runRandomSequence(context(), {40, 36, 40}, 8, 500, true, true, 31);
    runRandomSequence(context(), {40, 36, 40}, 8, 300, false, true, 32);
}

TEST_F(GpuTest, SingleBufferedWorldEdits)
{
    std::mt19937 rng(41);
    glm::ivec3 size(50, 30, 20);
    VoxelVolume reference(size);
    GpuWorld world(context(), {size, 8, false});
    world.upload(reference);
    GpuEditor editor(context(), world);
    std::vector<EditCommand> batch;
    for (int i = 0; i < 400; ++i) {
        batch.push_back(randomEdit(rng, size, false));
        applyEdit(reference, batch.back());
    }
    editor.apply(batch);
    expectWorldMatches(world, reference, "single buffered");
}

TEST_F(GpuTest, EditsOutsideTheVolumeAreClipped)
{
    glm::ivec3 size(24, 16, 20);
    VoxelVolume reference(size, 1);
    GpuWorld world(context(), {size, 4, true});
    world.upload(reference);
    GpuEditor editor(context(), world);
    std::vector<EditCommand> edits;
    edits.push_back(boxEdit(EditOp::CarveBox, {-100, -100, -100}, {5, 200, 7}, 0));
    edits.push_back(boxEdit(EditOp::FillBox, {20, 10, 15}, {1000, 1000, 1000}, 3));
    edits.push_back(boxEdit(EditOp::FillBox, {30, 0, 0}, {40, 16, 20}, 4)); // entirely outside
    edits.push_back(boxEdit(EditOp::FillBox, {-2147483647, -2147483647, -2147483647}, {2147483647, 2, 2147483647}, 6));
    edits.push_back(sphereEdit(EditOp::CarveSphere, {-3.0f, 8.0f, 10.0f}, 7.5f, 0));
    edits.push_back(sphereEdit(EditOp::CarveSphere, {100.0f, 8.0f, 10.0f}, 7.5f, 0)); // outside
    edits.push_back(sphereEdit(EditOp::Paint, {12.0f, 8.0f, 10.0f}, 1e30f, 7));       // covers everything
    edits.push_back(sphereEdit(EditOp::CarveSphere, {12.0f, 8.0f, 10.0f}, std::nanf(""), 0));
    edits.push_back(sphereEdit(EditOp::CarveSphere, {12.0f, 8.0f, 10.0f}, -4.0f, 0));
    edits.push_back(sphereEdit(EditOp::FillSphere, {std::numeric_limits<float>::infinity(), 8.0f, 10.0f}, 4.0f, 2));
    EditCommand capsule;
    capsule.op = EditOp::CarveCapsule;
    capsule.from = {-50.0f, 4.0f, 4.0f};
    capsule.to = {80.0f, 12.0f, 16.0f};
    capsule.radius = 2.5f;
    edits.push_back(capsule);
    EditCommand set;
    set.op = EditOp::SetVoxel;
    set.material = 9;
    for (glm::ivec3 at : {glm::ivec3(-1, 0, 0), glm::ivec3(0, 16, 0), glm::ivec3(23, 15, 19), glm::ivec3(24, 0, 0)}) {
        set.at = at;
        edits.push_back(set);
    }
    for (const EditCommand& e : edits) applyEdit(reference, e);
    editor.apply(edits);
    expectWorldMatches(world, reference, "clipped edits");
    EXPECT_EQ(reference.at({23, 15, 19}), 9);
}

TEST_F(GpuTest, RegionUploadsMixWithEdits)
{
    std::mt19937 rng(51);
    std::uniform_int_distribution<int> pos(-10, 40), ext(1, 17), mat(0, 6);
    glm::ivec3 size(37, 29, 41);
    VoxelVolume reference(size);
    GpuWorld world(context(), {size, 8, true});
    world.upload(reference);
    GpuEditor editor(context(), world);
    for (int round = 0; round < 30; ++round) {
        VoxelVolume region({ext(rng), ext(rng), ext(rng)});
        for (auto& v : region.data()) v = MaterialId(mat(rng) > 2 ? mat(rng) : 0);
        glm::ivec3 origin(pos(rng), pos(rng), pos(rng));
        // Odd rounds put edits and the region in one batch: edits first, then the region.
        std::vector<EditCommand> edits;
        if (round % 2 == 1) edits = {randomEdit(rng, size, false), randomEdit(rng, size, false)};
        for (const EditCommand& e : edits) applyEdit(reference, e);
        for (int z = 0; z < region.size().z; ++z)
            for (int y = 0; y < region.size().y; ++y)
                for (int x = 0; x < region.size().x; ++x) {
                    glm::ivec3 p = origin + glm::ivec3(x, y, z);
                    if (reference.contains(p)) reference.set(p, region.at({x, y, z}));
                }
        if (edits.empty()) {
            editor.uploadRegion(origin, region);
        } else {
            RegionUpload upload{origin, &region};
            context().submitAndWait([&](VkCommandBuffer cmd) { editor.recordApply(cmd, edits, std::span<const RegionUpload>(&upload, 1)); });
        }
        expectWorldMatches(world, reference, concat("region round ", round));
        if (HasFatalFailure()) return;
    }
}

// Doubles spread over the exponent range the edit formulas can reach, with random, short and
// tie-producing mantissas.
double randomDouble(std::mt19937_64& rng)
{
    std::uniform_int_distribution<int> kind(0, 5), exponent(-320, 320);
    uint64_t bits = rng();
    double mantissa;
    switch (kind(rng)) {
    case 0: mantissa = double(bits % 2048) / 1024.0; break;                    // short mantissas: exact results, ties
    case 1: mantissa = 1.0 + double(bits >> 12) * 0x1p-52; break;              // full mantissas
    case 2: mantissa = 1.0 + 0x1p-52 * double(1 + bits % 3); break;            // just above a power of two
    case 3: mantissa = 2.0 - 0x1p-52 * double(1 + bits % 3); break;            // just below
    case 4: mantissa = double(bits % 100000) + 0.5; break;                     // voxel-centre like
    default: mantissa = 1.0 + double(bits >> 40) * 0x1p-24; break;             // float-widened
    }
    double v = std::ldexp(mantissa, exponent(rng) / (kind(rng) == 0 ? 8 : 1));
    return (rng() & 1) ? -v : v;
}

TEST_F(GpuTest, ExactDoubleArithmeticMatchesCpuBitForBit)
{
    edit_gpu::requireEditFeatures(context(), "test");
    std::mt19937_64 rng(77);
    std::vector<glm::uvec4> inputs;
    std::vector<std::pair<double, double>> pairs;
    for (int i = 0; i < 20000; ++i) {
        double a = randomDouble(rng), b = randomDouble(rng);
        if (i % 7 == 0) b = a * std::ldexp(1.0, -int(rng() % 60)) * ((rng() & 1) ? 1.0 : -1.0); // near cancellation / small shifts
        if (i % 11 == 0) b = -a;                                                                  // exact zero
        if (i % 13 == 0) a = 0.0;
        if (i % 17 == 0) b = std::ldexp(std::abs(a), -53);                                        // half an ulp: ties in add
        pairs.push_back({a, b});
        uint64_t ab, bb;
        std::memcpy(&ab, &a, 8);
        std::memcpy(&bb, &b, 8);
        inputs.push_back(glm::uvec4(uint32_t(ab), uint32_t(ab >> 32), uint32_t(bb), uint32_t(bb >> 32)));
    }
    gpu::Buffer in(context(), {inputs.size() * sizeof(glm::uvec4)});
    gpu::Buffer out(context(), {inputs.size() * 3 * sizeof(glm::uvec4)});
    in.upload(inputs.data(), inputs.size() * sizeof(glm::uvec4));
    gpu::ComputePipeline pipeline(context(), {spirv_edit_double_check, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 4, "double check"});
    gpu::DescriptorSet set(context(), pipeline);
    set.bind(0, in).bind(1, out);
    uint32_t count = uint32_t(inputs.size());
    context().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.bind(cmd, set.handle());
        pipeline.pushConstants(cmd, &count, 4);
        vkCmdDispatch(cmd, (count + 63) / 64, 1, 1);
    });
    std::vector<glm::uvec4> results = out.downloadAll<glm::uvec4>();
    auto bitsOf = [](double d) {
        uint64_t b;
        std::memcpy(&b, &d, 8);
        return b;
    };
    auto gpuValue = [](glm::uvec4 v, int half) { return uint64_t(v[half * 2]) | uint64_t(v[half * 2 + 1]) << 32; };
    int bad = 0;
    for (size_t i = 0; i < pairs.size() && bad < 10; ++i) {
        auto [a, b] = pairs[i];
        // Zero results: the sign of zero is not part of the contract (only compared, never divided by).
        auto same = [&](uint64_t gpu, double cpu) { return cpu == 0.0 ? (gpu << 1) == 0 : gpu == bitsOf(cpu); };
        bool ok = same(gpuValue(results[3 * i], 0), a + b) && same(gpuValue(results[3 * i], 1), a - b) && same(gpuValue(results[3 * i + 1], 0), a * b) &&
                  (b == 0.0 || same(gpuValue(results[3 * i + 1], 1), a / b)) && results[3 * i + 2].x == uint32_t(a <= b) && results[3 * i + 2].y == uint32_t(a < b);
        if (!ok) {
            ++bad;
            ADD_FAILURE() << std::hexfloat << "a=" << a << " b=" << b << " sum " << a + b << " prod " << a * b << " quot " << a / b;
        }
    }
    EXPECT_EQ(bad, 0);
}

TEST_F(GpuTest, WorldSimulationAppliesTimedEdits)
{
    Scene scene = parseScene(R"({
        "world": {"size": [40, 32, 36], "generator": "empty"},
        "edits": [{"frame": 0, "op": "fill_box", "min": [0, 0, 0], "max": [40, 10, 36], "material": 1},
                  {"frame": 2, "op": "carve_sphere", "center": [20, 10, 18], "radius": 6},
                  {"frame": 2, "op": "fill_sphere", "center": [10, 20, 10], "radius": 3.5, "material": 2},
                  {"frame": 5, "op": "set", "at": [1, 30, 1], "material": 3}]
    })", ".", "timed.json");
    WorldSimulation simulation(context(), simulationDesc(scene));
    VoxelVolume reference(scene.world.size);
    for (int frame = 0; frame < 7; ++frame) {
        for (const EditDesc& e : scene.edits)
            if (e.frame == frame) applyEdit(reference, e.command);
        simulation.advanceFrame();
        EXPECT_EQ(simulation.solidCount(), reference.solidCount()) << "frame " << frame;
    }
    EXPECT_EQ(simulation.frame(), 7);
    expectWorldMatches(simulation.world(), reference, "timed edits");

    // Queued edits apply on the next frame.
    EditCommand carve;
    carve.op = EditOp::CarveBox;
    carve.min = {0, 0, 0};
    carve.max = {5, 5, 5};
    simulation.queue().push(carve);
    applyEdit(reference, carve);
    simulation.advanceFrame();
    EXPECT_EQ(simulation.solidCount(), reference.solidCount());
    EXPECT_EQ(simulation.lastFrame().edits.emptiedVoxels, 125u);
}

TEST_F(GpuTest, EntityTargetedEditsChangeTheEntityVolume)
{
    Scene scene = parseScene(R"({
        "world": {"size": [16, 16, 16], "generator": "empty"},
        "entities": [{"name": "crate", "shape": {"box": {"size": [4, 4, 4]}}, "material": 1, "position": [8, 8, 8]}],
        "edits": [{"frame": 1, "target": "crate", "op": "carve_sphere", "center": [2, 2, 2], "radius": 1}]
    })", ".", "entity.json");
    {
        // Without attached entities an entity target is an error naming the scene.
        WorldSimulation simulation(context(), simulationDesc(scene));
        simulation.advanceFrame();
        try {
            simulation.advanceFrame();
            FAIL() << "expected an Error";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("no entities attached"), std::string::npos) << e.what();
        }
    }
    WorldSimulation simulation(context(), simulationDesc(scene));
    Registry registry;
    std::vector<Entity> ids = spawnSceneEntities(scene, registry);
    simulation.attachEntities(&registry);
    simulation.advanceFrame();
    EXPECT_EQ(registry.get<VoxelBody>(ids[0]).volume.solidCount(), 64u);
    registry.get<VoxelBody>(ids[0]).dirty = false;
    simulation.advanceFrame(); // frame 1: the carve
    const VoxelBody& body = registry.get<VoxelBody>(ids[0]);
    EXPECT_EQ(body.volume.solidCount(), 64u - 8u);
    EXPECT_TRUE(body.dirty);
    EXPECT_EQ(simulation.solidCount(), 0u); // the world is untouched
    simulation.queue().push(EditCommand{EditOp::FillBox, {0, 0, 0}, {1, 1, 1}}, "nobody");
    EXPECT_THROW(simulation.advanceFrame(), Error);
}

// ---------------------------------------------------------------- the tools, end to end

namespace fs = std::filesystem;

using test::runTool;
using test::ToolRun;

class CliEditTools : public ::testing::Test {
protected:
    void SetUp() override
    {
        dir = fs::temp_directory_path() / ("voxel-edit-cli-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    fs::path write(const std::string& name, const std::string& text)
    {
        std::ofstream(dir / name) << text;
        return dir / name;
    }
    fs::path dir;
};

const char* kSandScene = R"({
  "world": {"size": [40, 40, 36], "generator": "empty"},
  "entities": [{"name": "crate", "shape": {"box": {"size": [4, 5, 6]}}, "material": 1, "position": [10, 30, 10]}],
  "edits": [{"frame": 0, "op": "fill_box", "min": [0, 0, 0], "max": [40, 3, 36], "material": 1},
            {"frame": 0, "op": "fill_box", "min": [16, 20, 14], "max": [22, 34, 20], "material": 5},
            {"frame": 6, "op": "carve_sphere", "center": [19, 3, 17], "radius": 4.5},
            {"frame": 9, "op": "fill_sphere", "center": [30, 30, 30], "radius": 2.5, "material": 5}]
})";

// The scene's world after `frames` frames, by the CPU references (applyEdit, fallingTickCpu).
VoxelVolume cpuFrames(const Scene& scene, int frames)
{
    VoxelVolume world(scene.world.size);
    const Palette palette = scene.palette();
    for (int f = 0; f < frames; ++f) {
        for (const EditDesc& e : scene.edits)
            if (e.frame == f) applyEdit(world, e.command);
        fallingTickCpu(world, palette, uint32_t(f));
    }
    return world;
}

TEST_F(CliEditTools, SimulateWritesTheStateOfTheWorld)
{
    const fs::path scenePath = write("sand.json", kSandScene);
    const Scene scene = loadScene(scenePath);
    const fs::path out = dir / "state.json";
    ToolRun run = runTool(concat("simulate ", scenePath.string(), " --steps 40 --out ", out.string()), dir);
    ASSERT_EQ(run.status, 0) << run.err;
    std::ifstream in(out);
    const nlohmann::json state = nlohmann::json::parse(in);
    EXPECT_EQ(state["steps"], 40);
    EXPECT_EQ(state["world"]["solid_voxels"].get<uint64_t>(), cpuFrames(scene, 40).solidCount());
    ASSERT_EQ(state["entities"].size(), 1u);
    EXPECT_EQ(state["entities"][0]["name"], "crate");
    EXPECT_EQ(state["entities"][0]["voxel_count"], 120);
    EXPECT_EQ(state["entities"][0]["rotation"], nlohmann::json::array({1.0, 0.0, 0.0, 0.0}));
    for (const char* key : {"position", "velocity", "angular_velocity", "mass", "asleep"}) EXPECT_TRUE(state["entities"][0].contains(key)) << key;
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) files += entry.path().filename().string().find("state") != std::string::npos;
    EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}

TEST_F(CliEditTools, PickReportsTheVoxelOfTheSimulatedWorld)
{
    const fs::path scenePath = write("sand.json", kSandScene);
    const Scene scene = loadScene(scenePath);
    const VoxelVolume world = cpuFrames(scene, 12);
    for (const char* mode : {"", " --cpu"}) {
        ToolRun run = runTool(concat("pick ", scenePath.string(), " --origin 19.5,39,17.25 --dir 0.01,-1,0.02 --frames 12 --json", mode), dir);
        ASSERT_EQ(run.status, 0) << run.err;
        const nlohmann::json hit = nlohmann::json::parse(run.out);
        PickResult cpu = pickCpu(world, {19.5, 39.0, 17.25}, {0.01, -1.0, 0.02});
        ASSERT_TRUE(cpu.hit);
        ASSERT_TRUE(hit["hit"].get<bool>()) << run.out;
        EXPECT_EQ(hit["voxel"], nlohmann::json::array({cpu.voxel.x, cpu.voxel.y, cpu.voxel.z})) << mode;
        EXPECT_EQ(hit["normal"], nlohmann::json::array({cpu.normal.x, cpu.normal.y, cpu.normal.z})) << mode;
        EXPECT_NEAR(hit["distance"].get<double>(), cpu.distance, 1e-3) << mode;
    }
    ToolRun miss = runTool(concat("pick ", scenePath.string(), " --origin 5,39,5 --dir 0,1,0"), dir);
    ASSERT_EQ(miss.status, 0) << miss.err;
    EXPECT_EQ(miss.out, "miss\n");
}

TEST_F(CliEditTools, BadInputIsOneLineAndWritesNothing)
{
    const fs::path scenePath = write("sand.json", kSandScene);
    const fs::path out = dir / "state.json";
    for (const std::string& args : {concat("simulate ", scenePath.string(), " --steps 3"), concat("simulate ", scenePath.string(), " --steps -2 --out ", out.string()),
                                    concat("simulate ", (dir / "missing.json").string(), " --steps 3 --out ", out.string()),
                                    concat("pick ", scenePath.string(), " --origin 1,2 --dir 0,1,0"), concat("pick ", scenePath.string(), " --origin 1,2,3 --dir 0,0,0"),
                                    concat("pick ", scenePath.string(), " --origin 1,2,3 --dir a,b,c"), concat("pick ", scenePath.string(), " --dir 0,1,0")}) {
        ToolRun run = runTool(args, dir);
        EXPECT_NE(run.status, 0) << args;
        EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << args << ": " << run.err;
    }
    EXPECT_FALSE(fs::exists(out));
    const fs::path entityScene = write("entity.json", R"({
      "world": {"size": [16, 16, 16], "generator": "empty"},
      "entities": [{"name": "crate", "shape": {"box": {"size": [4, 4, 4]}}, "material": 1, "position": [8, 8, 8]}],
      "edits": [{"frame": 0, "target": "crate", "op": "carve_sphere", "center": [2, 2, 2], "radius": 1}]
    })");
    // An edit targeting an entity changes that entity's own voxels: a radius-1 sphere centred on a
    // voxel corner covers the 8 voxels around it.
    ToolRun run = runTool(concat("simulate ", entityScene.string(), " --steps 2 --out ", out.string()), dir);
    ASSERT_EQ(run.status, 0) << run.err;
    std::ifstream in(out);
    nlohmann::json state = nlohmann::json::parse(in);
    EXPECT_EQ(state["entities"][0]["name"], "crate");
    EXPECT_EQ(state["entities"][0]["voxel_count"], 64 - 8);
}

TEST(EditQueue, KeepsOrderPerTarget)
{
    EditQueue queue;
    EditCommand a, b, c;
    a.material = 1;
    b.material = 2;
    c.material = 3;
    queue.push(a);
    queue.push(b, "crate");
    queue.push(c, "world");
    EXPECT_EQ(queue.size(), 2u);
    EXPECT_EQ(queue.size("crate"), 1u);
    auto world = queue.take();
    ASSERT_EQ(world.size(), 2u);
    EXPECT_EQ(world[0].material, 1);
    EXPECT_EQ(world[1].material, 3);
    EXPECT_EQ(queue.targets(), std::vector<std::string>{"crate"});
    EXPECT_EQ(queue.take("crate").size(), 1u);
    EXPECT_TRUE(queue.empty());
}

} // namespace
} // namespace voxel
