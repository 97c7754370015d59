// OpenVDB import: every file in tests/data/vdb against its vdb_print ground truth in SOURCES.md, files
// made here with vdb_tool against analytic or brute-force interior counts, transforms and resampling,
// limits, and damaged or hostile files (each must give one Error, never a crash or a hang).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "core/error.h"
#include "io/native_volume.h"
#include "io/vdb_import.h"
#include "io/vdb_layout.h"

namespace voxel {
namespace {

const std::filesystem::path kAssets = std::filesystem::path(VOXEL_TEST_DATA_DIR) / "vdb";

[[maybe_unused]] std::string readBytes(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string errorOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

#ifdef VOXEL_WITH_OPENVDB

// --- ground truth: the vdb_print -l -m listings in SOURCES.md ---------------------------------------

struct TruthGrid {
    std::string name;
    std::string treeType;
    std::string gridClass = "unknown";
    uint64_t activeVoxels = 0;
    uint64_t activeTiles = 0;
    bool empty = false;
    glm::ivec3 bboxMin{0}, bboxMax{0};
    glm::dvec3 voxelSize{0.0};
};

uint64_t parseCount(std::string text)
{
    text.erase(std::remove(text.begin(), text.end(), ','), text.end());
    return std::stoull(text);
}

std::string after(const std::string& line, const std::string& key)
{
    const size_t at = line.find(key);
    std::string rest = line.substr(at + key.size());
    rest.erase(0, rest.find_first_not_of(' '));
    return rest;
}

std::map<std::string, std::vector<TruthGrid>> parseSources()
{
    std::ifstream in(kAssets / "SOURCES.md");
    std::map<std::string, std::vector<TruthGrid>> files;
    std::string line, file;
    while (std::getline(in, line)) {
        if (line.rfind("## ", 0) == 0) file.clear();
        if (line.rfind("### ", 0) == 0) {
            file = line.substr(4);
            if (file.size() < 4 || file.compare(file.size() - 4, 4, ".vdb") != 0) file.clear();
            else files[file];
            continue;
        }
        if (file.empty()) continue;
        std::vector<TruthGrid>& grids = files[file];
        if (line.rfind("Name:", 0) == 0) {
            grids.push_back({});
            grids.back().name = line.size() > 6 ? line.substr(6) : "";
            continue;
        }
        if (grids.empty()) continue;
        TruthGrid& g = grids.back();
        if (line.find("  Type: ") == 0) g.treeType = after(line, "Type:");
        if (line.find("Number of active voxels:") != std::string::npos) g.activeVoxels = parseCount(after(line, "voxels:"));
        if (line.find("Number of active tiles:") != std::string::npos) g.activeTiles = parseCount(after(line, "tiles:"));
        if (line.find("Tree is empty!") != std::string::npos) g.empty = true;
        if (line.find("  class: ") == 0) g.gridClass = after(line, "class:");
        if (line.find("Bounding box of active voxels:") != std::string::npos) {
            int v[6];
            if (std::sscanf(after(line, "voxels:").c_str(), "[%d, %d, %d] -> [%d, %d, %d]", &v[0], &v[1], &v[2], &v[3],
                            &v[4], &v[5]) != 6)
                throw std::runtime_error("SOURCES.md: cannot read " + line);
            g.bboxMin = {v[0], v[1], v[2]};
            g.bboxMax = {v[3], v[4], v[5]};
        }
        if (line.find("  voxel size: ") == 0) g.voxelSize = glm::dvec3(std::stod(after(line, "size:")));
        if (line.find("  voxel dimensions: ") == 0) {
            double v[3];
            if (std::sscanf(after(line, "dimensions:").c_str(), "[%lf, %lf, %lf]", &v[0], &v[1], &v[2]) != 3)
                throw std::runtime_error("SOURCES.md: cannot read " + line);
            g.voxelSize = {v[0], v[1], v[2]};
        }
    }
    return files;
}

std::vector<std::string> assetFiles()
{
    std::vector<std::string> names;
    for (const char* folder : {"", "generated"}) {
        for (const auto& entry : std::filesystem::directory_iterator(kAssets / folder)) {
            if (entry.path().extension() != ".vdb") continue;
            names.push_back(std::string(folder).empty() ? entry.path().filename().string()
                                                        : std::string(folder) + "/" + entry.path().filename().string());
        }
    }
    std::sort(names.begin(), names.end());
    return names;
}

TEST(VdbAssets, EveryFileHasGroundTruth)
{
    const auto truth = parseSources();
    const auto files = assetFiles();
    ASSERT_GE(files.size(), 19u);
    for (const std::string& file : files) {
        ASSERT_TRUE(truth.count(file)) << file << " has no section in SOURCES.md";
        EXPECT_FALSE(truth.at(file).empty()) << file;
    }
}

TEST(VdbAssets, InspectAgreesWithVdbPrint)
{
    const auto truth = parseSources();
    for (const std::string& file : assetFiles()) {
        SCOPED_TRACE(file);
        const std::vector<VdbGridInfo> grids = inspectVdb(kAssets / file);
        const std::vector<TruthGrid>& expected = truth.at(file);
        ASSERT_EQ(grids.size(), expected.size());
        // vdb_print lists grids by name; grids of one name keep their file order.
        std::map<std::string, size_t> nextOfName;
        for (const TruthGrid& t : expected) {
            SCOPED_TRACE(t.name);
            size_t& skip = nextOfName[t.name];
            const VdbGridInfo* g = nullptr;
            size_t seen = 0;
            for (const VdbGridInfo& candidate : grids)
                if (candidate.name == t.name && seen++ == skip) g = &candidate;
            ASSERT_NE(g, nullptr);
            ++skip;
            EXPECT_EQ(g->treeType, t.treeType);
            EXPECT_EQ(g->gridClass, t.gridClass);
            EXPECT_EQ(g->activeVoxels, t.activeVoxels);
            if (!g->countsFromMetadata) {
                EXPECT_EQ(g->activeTiles, t.activeTiles);
            }
            EXPECT_EQ(g->empty, t.empty || t.activeVoxels == 0);
            if (!t.empty && t.activeVoxels > 0) {
                EXPECT_EQ(g->bboxMin, t.bboxMin);
                EXPECT_EQ(g->bboxMax, t.bboxMax);
            }
            for (int axis = 0; axis < 3; ++axis) // vdb_print rounds to 3 significant digits
                EXPECT_NEAR(g->voxelSize[axis], t.voxelSize[axis], 5e-3 * t.voxelSize[axis]);
            EXPECT_EQ(g->importable, !g->empty && g->treeType.find("ptdataidx") == std::string::npos);
            if (!g->importable) {
                EXPECT_FALSE(g->skipReason.empty());
            }
        }
    }
}

TEST(VdbAssets, EveryImportableGridImports)
{
    for (const std::string& file : assetFiles()) {
        for (const VdbGridInfo& g : inspectVdb(kAssets / file)) {
            if (!g.importable) continue;
            SCOPED_TRACE(file + " grid " + std::to_string(g.index));
            VdbImportOptions options;
            options.grid = std::to_string(g.index);
            VdbImportResult result;
            const std::string error = errorOf([&] { result = importVdb(kAssets / file, options); });
            if (!error.empty()) {
                // Only fog grids whose densities are all below the threshold (tinyvdbio's are all zero).
                EXPECT_NE(error.find("no voxel is solid under the fog rule"), std::string::npos) << error;
                options.rule = VdbSolidRule::Active;
                result = importVdb(kAssets / file, options);
                EXPECT_EQ(result.solidVoxels, g.activeVoxels);
            }
            EXPECT_GT(result.solidVoxels, 0u);
            EXPECT_EQ(result.solidVoxels, result.volume.solidCount());
            EXPECT_EQ(result.gridIndex, g.index);
            // The volume is cropped to its solid voxels: every face touches one.
            const glm::ivec3 s = result.volume.size();
            bool lowX = false, highX = false;
            for (int z = 0; z < s.z; ++z)
                for (int y = 0; y < s.y; ++y) {
                    lowX = lowX || result.volume.at({0, y, z}) != kEmpty;
                    highX = highX || result.volume.at({s.x - 1, y, z}) != kEmpty;
                }
            EXPECT_TRUE(lowX && highX);
            if (result.rule == VdbSolidRule::Active && !result.resampled) {
                EXPECT_EQ(result.solidVoxels, g.activeVoxels);
            }
        }
    }
}

TEST(VdbImport, LevelSetInteriorIncludesInactiveTiles)
{
    // generated/bool_interior_of_gaffer_ls_sphere.vdb holds exactly the voxels and tiles (active or not)
    // of the Gaffer level set whose value is below zero: the two imports must be the same volume.
    const VdbImportResult levelSet = importVdb(kAssets / "gaffer_ls_sphere_v1.1_half.vdb");
    const VdbImportResult mask = importVdb(kAssets / "generated" / "bool_interior_of_gaffer_ls_sphere.vdb");
    EXPECT_EQ(levelSet.rule, VdbSolidRule::LevelSet);
    EXPECT_EQ(mask.rule, VdbSolidRule::Active);
    EXPECT_EQ(levelSet.solidVoxels, 903939u);
    EXPECT_EQ(mask.solidVoxels, 903939u);
    EXPECT_EQ(levelSet.indexOffset, mask.indexOffset);
    EXPECT_EQ(levelSet.volume.size(), mask.volume.size());
    EXPECT_TRUE(levelSet.volume.data() == mask.volume.data());
}

TEST(VdbImport, HalfFloatAndCompressionVariantsAgree)
{
    // The same sphere stored uncompressed, as halves, and (in the two-grid file) with active-mask only.
    const auto plain = importVdb(kAssets / "generated" / "ls_sphere_r1_d24_uncompressed.vdb");
    const auto half = importVdb(kAssets / "generated" / "ls_sphere_r1_d24_half.vdb");
    VdbImportOptions sphere;
    sphere.grid = "sphere";
    const auto zipFile = importVdb(kAssets / "generated" / "grad_vec3s_zip_plus_ls_sphere_d24.vdb", sphere);
    EXPECT_EQ(plain.volume.data(), zipFile.volume.data());
    // Half precision may flip voxels whose distance rounds across zero; there are none here.
    EXPECT_EQ(plain.volume.data(), half.volume.data());
    EXPECT_EQ(plain.solidVoxels, 2969u);
}

TEST(VdbImport, InstancedGridSharesItsParentsTree)
{
    // OpenVDB writes a grid whose tree another grid already holds as an "instance": a descriptor naming
    // the parent, then only compression flags, metadata and transform. No asset file has one, so one is
    // spliced here after the grid of a single-grid file.
    const std::string bytes = readBytes(kAssets / "generated" / "ls_sphere_r1_d24_uncompressed.vdb");
    const vdb::FileLayout layout = vdb::parseLayout(bytes, "sphere.vdb");
    ASSERT_EQ(layout.grids.size(), 1u);
    const vdb::GridLayout& parent = layout.grids[0];
    const size_t descriptorEnd =
        parent.begin + 12 + parent.uniqueName.size() + parent.storedType.size() + parent.instanceParent.size() + 24;
    const size_t transformEnd = size_t(parent.transform.data() - bytes.data()) + parent.transform.size();

    std::string file = bytes.substr(0, parent.end);
    const int32_t two = 2;
    std::memcpy(file.data() + parent.begin - 4, &two, 4); // the grid count precedes the first descriptor
    auto putString = [&](const std::string& text) {
        const uint32_t n = uint32_t(text.size());
        file.append(reinterpret_cast<const char*>(&n), 4);
        file.append(text);
    };
    putString("copy");
    putString(parent.storedType);
    putString(parent.uniqueName);
    const int64_t gridPos = int64_t(file.size() + 24), blockPos = 0,
                  endPos = gridPos + int64_t(transformEnd - descriptorEnd);
    for (int64_t offset : {gridPos, blockPos, endPos}) file.append(reinterpret_cast<const char*>(&offset), 8);
    file.append(bytes, descriptorEnd, transformEnd - descriptorEnd); // compression, metadata, transform

    const VdbFileInfo info = inspectVdbBytes(file, "instanced.vdb");
    ASSERT_EQ(info.grids.size(), 2u);
    EXPECT_EQ(info.grids[1].name, "copy");
    EXPECT_EQ(info.grids[1].activeVoxels, info.grids[0].activeVoxels);
    VdbImportOptions options;
    options.grid = "copy";
    const VdbImportResult copy = importVdbBytes(file, "instanced.vdb", options);
    EXPECT_EQ(copy.gridIndex, 1);
    EXPECT_EQ(copy.volume.data(), importVdbBytes(file, "instanced.vdb").volume.data());
    EXPECT_EQ(copy.solidVoxels, 2969u);
}

TEST(VdbImport, GridSelection)
{
    const auto two = kAssets / "usd_densityAndHeat_2grids_v5.2.vdb";
    VdbImportOptions options;
    EXPECT_EQ(importVdb(two, options).gridName, "density");
    options.grid = "heat";
    EXPECT_EQ(importVdb(two, options).gridIndex, 1);
    options.grid = "1";
    EXPECT_EQ(importVdb(two, options).gridName, "heat");
    options.grid = "smoke";
    const std::string missing = errorOf([&] { importVdb(two, options); });
    EXPECT_NE(missing.find("no grid 'smoke'"), std::string::npos) << missing;
    EXPECT_NE(missing.find("'heat'"), std::string::npos) << missing;
    options.grid = "7";
    EXPECT_NE(errorOf([&] { importVdb(two, options); }), "");

    // Three grids named "density": by unique name or index.
    const auto three = kAssets / "arnoldusd_grids_3x_density_v11.vdb";
    options.grid = "density[1]";
    const auto second = importVdb(three, options);
    EXPECT_EQ(second.gridIndex, 1);
    options.grid = "2";
    EXPECT_EQ(importVdb(three, options).gridIndex, 2);
    options.grid = "density";
    EXPECT_EQ(importVdb(three, options).gridIndex, 0);
}

TEST(VdbImport, PointAndEmptyGridsAreRefusedClearly)
{
    for (const char* file : {"gaffer_points_ptdata_v3.3.vdb", "arnoldusd_pointgrid_ptdata_v11.vdb"}) {
        const std::string byDefault = errorOf([&] { importVdb(kAssets / file); });
        EXPECT_NE(byDefault.find("no importable grid"), std::string::npos) << byDefault;
        VdbImportOptions options;
        options.grid = "points";
        const std::string asked = errorOf([&] { importVdb(kAssets / file, options); });
        EXPECT_NE(asked.find("point grid"), std::string::npos) << asked;
    }
    const std::string empty = errorOf([&] { importVdb(kAssets / "hsim_empty_density_v10.vdb"); });
    EXPECT_NE(empty.find("no importable grid"), std::string::npos) << empty;
    VdbImportOptions options;
    options.grid = "obstacles";
    const std::string emptyInt = errorOf([&] { importVdb(kAssets / "usd_blender_smoke_000001_empty_4grids.vdb", options); });
    EXPECT_NE(emptyInt.find("empty"), std::string::npos) << emptyInt;
}

TEST(VdbImport, VectorGridsByActiveStateOrMagnitude)
{
    const auto file = kAssets / "generated" / "grad_vec3s_zip_plus_ls_sphere_d24.vdb";
    VdbImportOptions options;
    options.grid = "grad_sphere";
    EXPECT_EQ(importVdb(file, options).solidVoxels, 6198u);
    // The gradient of a distance field has length about one across the band.
    options.vectorThreshold = 0.5f;
    const auto byLength = importVdb(file, options);
    EXPECT_EQ(byLength.rule, VdbSolidRule::Fog);
    EXPECT_GT(byLength.solidVoxels, 3000u);
    EXPECT_LE(byLength.solidVoxels, 6198u);
    options.vectorThreshold = 10.0f;
    EXPECT_NE(errorOf([&] { importVdb(file, options); }).find("no voxel is solid"), std::string::npos);
    // Active tiles expand to their voxels.
    EXPECT_EQ(importVdb(kAssets / "zeno_vel_vec3s_tiles_v7.2.vdb").solidVoxels, 1000000u);
}

TEST(VdbImport, MaterialsFromValueRanges)
{
    VdbImportOptions options;
    options.material = 7;
    options.fogThreshold = 0.0f;
    options.materialRanges = {{0.5f, 2}, {0.9f, 3}};
    const auto fog = importVdb(kAssets / "generated" / "fog_sphere_r1_d64.vdb", options);
    std::array<uint64_t, 256> counts{};
    for (MaterialId m : fog.volume.data()) ++counts[m];
    EXPECT_GT(counts[7], 0u); // 0 < density < 0.5
    EXPECT_GT(counts[2], 0u);
    EXPECT_GT(counts[3], counts[2]); // the interior (density 1) is the bulk
    EXPECT_EQ(counts[7] + counts[2] + counts[3], fog.solidVoxels);
    options.material = 0;
    EXPECT_NE(errorOf([&] { importVdb(kAssets / "generated" / "fog_sphere_r1_d64.vdb", options); }), "");
}

TEST(VdbImport, TransformsAreHonoured)
{
    // Translation: voxel (0,0,0)'s minimum corner in world units.
    const auto fog = importVdb(kAssets / "gaffer_arnold_fog_sphere_v3.0.vdb");
    EXPECT_FALSE(fog.resampled);
    EXPECT_NEAR(fog.voxelSize, 0.2, 1e-6); // stored as a float by Houdini
    for (int axis = 0; axis < 3; ++axis)
        EXPECT_NEAR(fog.worldOrigin[axis], (axis == 1 ? 2.0 : 0.0) + 0.2 * (fog.indexOffset[axis] - 0.5), 1e-6);

    // Non-uniform voxels [0.703, 0.703, 0.716] resampled to cubes of the smallest edge keep the volume.
    const auto stretched = importVdb(kAssets / "usd_densityAndHeat_2grids_v5.2.vdb");
    EXPECT_TRUE(stretched.resampled);
    EXPECT_NEAR(double(stretched.solidVoxels), 6124.0 * 0.716455 / 0.703377, 0.05 * 6124.0);
}

TEST(VdbImport, ResamplingScalesCounts)
{
    const auto file = kAssets / "generated" / "ls_sphere_r1_d64_blosc.vdb";
    const auto native = importVdb(file);
    EXPECT_FALSE(native.resampled);
    EXPECT_EQ(native.solidVoxels, 101769u);
    VdbImportOptions options;
    options.voxelSize = native.voxelSize; // the same size explicitly: still a direct copy
    const auto same = importVdb(file, options);
    EXPECT_FALSE(same.resampled);
    EXPECT_EQ(same.volume.data(), native.volume.data());

    const double sphere = 4.0 / 3.0 * M_PI; // radius 1 in world units
    options.voxelSize = native.voxelSize / 2.0;
    const auto fine = importVdb(file, options);
    EXPECT_TRUE(fine.resampled);
    EXPECT_NEAR(double(fine.solidVoxels), 8.0 * double(native.solidVoxels), 0.02 * 8.0 * double(native.solidVoxels));
    EXPECT_NEAR(double(fine.solidVoxels), sphere / std::pow(options.voxelSize, 3), 0.02 * sphere / std::pow(options.voxelSize, 3));
    options.voxelSize = native.voxelSize * 2.0;
    const auto coarse = importVdb(file, options);
    EXPECT_NEAR(double(coarse.solidVoxels), double(native.solidVoxels) / 8.0, 0.05 * double(native.solidVoxels) / 8.0);
}

TEST(VdbImport, SilhouetteMatchesAnalyticSphere)
{
    // An orthographic view down z of the imported unit sphere against the analytic disc.
    const auto r = importVdb(kAssets / "generated" / "ls_sphere_r1_d64_blosc.vdb");
    const glm::ivec3 s = r.volume.size();
    std::vector<char> column(size_t(s.x) * size_t(s.y), 0);
    for (int z = 0; z < s.z; ++z)
        for (int y = 0; y < s.y; ++y)
            for (int x = 0; x < s.x; ++x)
                if (r.volume.at({x, y, z}) != kEmpty) column[size_t(x) + size_t(s.x) * size_t(y)] = 1;
    const int pixels = 256;
    uint64_t both = 0, either = 0;
    for (int py = 0; py < pixels; ++py) {
        for (int px = 0; px < pixels; ++px) {
            const double u = -1.25 + 2.5 * (px + 0.5) / pixels, v = -1.25 + 2.5 * (py + 0.5) / pixels;
            const bool disc = u * u + v * v < 1.0;
            const int i = int(std::floor((u - r.worldOrigin.x) / r.voxelSize));
            const int j = int(std::floor((v - r.worldOrigin.y) / r.voxelSize));
            const bool hit = i >= 0 && j >= 0 && i < s.x && j < s.y && column[size_t(i) + size_t(s.x) * size_t(j)];
            both += disc && hit;
            either += disc || hit;
        }
    }
    EXPECT_GE(double(both) / double(either), 0.98);
}

TEST(VdbImport, LimitsThreadsAndProgress)
{
    const auto file = kAssets / "gaffer_ls_sphere_v1.1_half.vdb";
    VdbImportOptions options;
    options.maxVoxels = 100000;
    const std::string tooBig = errorOf([&] { importVdb(file, options); });
    EXPECT_NE(tooBig.find("119x119x119 = 1685159 voxels"), std::string::npos) << tooBig;
    EXPECT_NE(tooBig.find("limit of 100000"), std::string::npos) << tooBig;

    options.maxVoxels = VdbImportOptions{}.maxVoxels;
    options.threads = 1;
    std::vector<float> progress;
    options.progress = [&](float f) { progress.push_back(f); };
    const auto one = importVdb(file, options);
    options.threads = 2;
    options.progress = {};
    const auto two = importVdb(file, options);
    EXPECT_EQ(one.volume.data(), two.volume.data());
    ASSERT_FALSE(progress.empty());
    EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
    EXPECT_EQ(progress.front(), 0.0f);
    EXPECT_EQ(progress.back(), 1.0f);
}

// --- files made here with vdb_tool ------------------------------------------------------------------

class VdbToolFiles : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (std::system("command -v vdb_tool > /dev/null 2>&1") != 0) GTEST_SKIP() << "vdb_tool is not installed";
        dir_ = std::filesystem::temp_directory_path() /
               ("voxel-vdb-test-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override
    {
        if (!dir_.empty()) std::filesystem::remove_all(dir_);
    }
    std::filesystem::path make(const std::string& name, const std::string& actions)
    {
        const std::filesystem::path file = dir_ / name;
        const std::string command = "vdb_tool " + actions + " -write " + file.string() + " > /dev/null 2>&1";
        EXPECT_EQ(std::system(command.c_str()), 0) << command;
        return file;
    }
    std::filesystem::path dir_;
};

// Lattice points strictly inside a sphere of `radius` voxels centred on a lattice point.
uint64_t latticePointsInSphere(double radius)
{
    const int n = int(std::ceil(radius));
    uint64_t count = 0;
    for (int z = -n; z <= n; ++z)
        for (int y = -n; y <= n; ++y)
            for (int x = -n; x <= n; ++x) count += double(x * x + y * y + z * z) < radius * radius;
    return count;
}

TEST_F(VdbToolFiles, SphereInteriorIsExact)
{
    // r / voxel = 21.28: no lattice point lies on the surface, so the count is exact.
    const auto file = make("sphere.vdb", "-sphere r=1 voxel=0.047 width=3");
    const auto r = importVdb(file);
    EXPECT_EQ(r.rule, VdbSolidRule::LevelSet);
    EXPECT_EQ(r.solidVoxels, latticePointsInSphere(1.0 / 0.047));
    EXPECT_EQ(r.volume.size(), glm::ivec3(43)); // -21..21
}

TEST_F(VdbToolFiles, FogFromLevelSetCoversTheSameInterior)
{
    const auto file = make("fog.vdb", "-sphere r=1 voxel=0.047 width=3 -ls2fog");
    VdbImportOptions options;
    options.fogThreshold = 0.0f; // density > 0 exactly where the distance was < 0
    const auto r = importVdb(file, options);
    EXPECT_EQ(r.rule, VdbSolidRule::Fog);
    EXPECT_EQ(r.solidVoxels, latticePointsInSphere(1.0 / 0.047));
}

// Lattice points (index units) strictly inside every plane n.p < d.
uint64_t latticePointsInside(const std::vector<std::pair<glm::dvec3, double>>& planes, int extent)
{
    uint64_t count = 0;
    for (int z = -extent; z <= extent; ++z)
        for (int y = -extent; y <= extent; ++y)
            for (int x = -extent; x <= extent; ++x) {
                bool inside = true;
                for (const auto& [n, d] : planes) inside = inside && glm::dot(n, glm::dvec3(x, y, z)) < d;
                count += inside;
            }
    return count;
}

TEST_F(VdbToolFiles, PlatonicSolidsMatchTheirShapes)
{
    // OpenVDB's solids: circumradius 1 (its dodecahedron's vertices sit at 0.99332) except the cube, whose
    // edge is 1. Where the faces are easy to write down the lattice count is computed exactly; otherwise it
    // is held to the volume (lattice error well under 2% at this resolution).
    const double voxel = 0.03, scale = 1.0 / voxel; // world units to index units
    // Tetrahedron vertices (LevelSetPlatonic.h): top (0,1,0), base at y = -1/3.
    const std::vector<glm::dvec3> tetra = {{0.0, 1.0, 0.0},
                                           {-0.942810297, -0.333329707, 0.0},
                                           {0.471405149, -0.333329707, 0.816497624},
                                           {0.471405149, -0.333329707, -0.816497624}};
    std::vector<std::pair<glm::dvec3, double>> tetraPlanes;
    for (int skip = 0; skip < 4; ++skip) {
        std::vector<glm::dvec3> f;
        for (int i = 0; i < 4; ++i)
            if (i != skip) f.push_back(tetra[size_t(i)] * scale);
        glm::dvec3 n = glm::cross(f[1] - f[0], f[2] - f[0]);
        if (glm::dot(n, tetra[size_t(skip)] * scale - f[0]) > 0) n = -n;
        tetraPlanes.push_back({n, glm::dot(n, f[0])});
    }
    std::vector<std::pair<glm::dvec3, double>> octaPlanes;
    for (int s = 0; s < 8; ++s)
        octaPlanes.push_back({glm::dvec3((s & 1) ? -1 : 1, (s & 2) ? -1 : 1, (s & 4) ? -1 : 1), scale});

    const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
    const double dodecaEdge = 0.99332 * 4.0 / (std::sqrt(3.0) * (1.0 + std::sqrt(5.0)));
    const double icosaEdge = 1.0 / std::sin(2.0 * M_PI / 5.0);
    const std::map<int, double> expected{
        {4, double(latticePointsInside(tetraPlanes, 34))},
        {6, 33.0 * 33.0 * 33.0}, // |i| <= 16 < 16.67 on every axis
        {8, double(latticePointsInside(octaPlanes, 34))},
        {12, (15.0 + 7.0 * std::sqrt(5.0)) / 4.0 * std::pow(dodecaEdge * scale, 3)},
        {20, 5.0 * phi * phi / 6.0 * std::pow(icosaEdge * scale, 3)},
    };
    for (const auto& [faces, count] : expected) {
        SCOPED_TRACE(faces);
        const auto file = make("platonic" + std::to_string(faces) + ".vdb",
                               "-platonic faces=" + std::to_string(faces) + " scale=1 voxel=0.03 width=3");
        const auto r = importVdb(file);
        EXPECT_EQ(r.rule, VdbSolidRule::LevelSet);
        const double tolerance = (faces == 12 || faces == 20) ? 0.02 : 0.002;
        EXPECT_NEAR(double(r.solidVoxels), count, tolerance * count);
    }
}

TEST_F(VdbToolFiles, MeshToLevelSetBoxIsExact)
{
    // A box from -10.3 to 10.3 (x), -5.3 to 5.3 (y), -7.3 to 7.3 (z) at voxel size 1 holds exactly the
    // lattice points |i| <= 10, |j| <= 5, |k| <= 7.
    const std::filesystem::path obj = dir_ / "box.obj";
    std::ofstream out(obj);
    const double a = 10.3, b = 5.3, c = 7.3;
    for (int i = 0; i < 8; ++i) out << "v " << ((i & 1) ? a : -a) << " " << ((i & 2) ? b : -b) << " " << ((i & 4) ? c : -c) << "\n";
    out << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
    out.close();
    const auto file = make("box.vdb", "-read " + obj.string() + " -mesh2ls voxel=1 width=3");
    const auto r = importVdb(file);
    EXPECT_EQ(r.solidVoxels, 21u * 11u * 15u);
    EXPECT_EQ(r.volume.size(), glm::ivec3(21, 11, 15));
    EXPECT_EQ(r.indexOffset, glm::ivec3(-10, -5, -7));
}

TEST_F(VdbToolFiles, RotatedGridIsResampled)
{
    // A unit cube turned 45 degrees about y, resampled onto world-aligned voxels of its own size. With
    // half an edge of 10.96 voxels the solid lattice points are |j| <= 10 and |i| + |k| <= 15 (the
    // rotated faces lie at |i| + |k| = 15.5): 21 layers of 481.
    const double voxel = 0.5 / 10.96;
    const auto file = make("rotated.vdb", "-platonic faces=6 scale=1 voxel=" + std::to_string(voxel) +
                                              " width=3 -transform 'rotate=(0,0.7853981634,0)' vdb=0");
    const auto r = importVdb(file);
    EXPECT_TRUE(r.resampled);
    EXPECT_NEAR(double(r.solidVoxels), 21.0 * 481.0, 0.005 * 21.0 * 481.0);
    EXPECT_EQ(r.volume.size(), glm::ivec3(31, 21, 31));
    EXPECT_EQ(r.indexOffset, glm::ivec3(-15, -10, -15));
}

// --- damaged and hostile files ----------------------------------------------------------------------

void expectBad(const std::string& bytes, const std::string& fragment = "")
{
    const std::string error = errorOf([&] { importVdbBytes(bytes, "bad.vdb"); });
    EXPECT_NE(error, "") << "accepted " << bytes.size() << " bytes";
    EXPECT_EQ(error.rfind("bad.vdb", 0), 0u) << error;
    if (!fragment.empty()) {
        EXPECT_NE(error.find(fragment), std::string::npos) << error;
    }
    EXPECT_EQ(error.find('\n'), std::string::npos) << "not one line: " << error;
}

TEST(VdbBadInput, EmptyForeignAndMissingFiles)
{
    expectBad("", "empty");
    expectBad("hello, world", "not a VDB file");
    std::mt19937 rng(1);
    std::string noise(4096, '\0');
    for (char& c : noise) c = char(rng());
    expectBad(noise, "not a VDB file");
    std::string wrongMagic = readBytes(kAssets / "hsim_empty_density_v10.vdb");
    wrongMagic[1] = 'X';
    expectBad(wrongMagic, "not a VDB file");
    EXPECT_NE(errorOf([] { importVdb(kAssets / "no-such-file.vdb"); }).find("no-such-file.vdb"), std::string::npos);
    EXPECT_NE(errorOf([] { importVdb(kAssets); }).find("directory"), std::string::npos);
    EXPECT_NE(errorOf([] { inspectVdb(kAssets / "SOURCES.md"); }).find("not a VDB file"), std::string::npos);
}

TEST(VdbBadInput, EveryTruncationIsAnError)
{
    for (const char* file : {"gaffer_arnold_fog_sphere_v3.0.vdb", "usd_densityAndHeat_2grids_v5.2.vdb",
                             "generated/bool_interior_of_gaffer_ls_sphere.vdb", "gaffer_ls_sphere_v1.1_half.vdb"}) {
        SCOPED_TRACE(file);
        const std::string bytes = readBytes(kAssets / file);
        std::vector<size_t> cuts = {0, 1, 7, 8, 11, 12, 20, 21, 40, 57, 60, 64, 100, 200, 500};
        for (int i = 1; i < 40; ++i) cuts.push_back(bytes.size() * size_t(i) / 40);
        for (size_t back = 1; back <= 9; ++back) cuts.push_back(bytes.size() - back);
        for (size_t cut : cuts) {
            const std::string_view prefix = std::string_view(bytes).substr(0, cut);
            EXPECT_NE(errorOf([&] { inspectVdbBytes(prefix, "cut.vdb"); }), "") << "cut at " << cut;
        }
    }
}

TEST(VdbBadInput, HostileCountsAndSizes)
{
    // The smallest valid file: one empty float grid. Its layout is fixed (checked here), so fields can be
    // overwritten at known offsets.
    const std::string good = readBytes(kAssets / "hsim_empty_density_v10.vdb");
    ASSERT_EQ(good.size(), 577u);
    auto patched = [&](size_t offset, uint32_t value) {
        std::string bytes = good;
        std::memcpy(bytes.data() + offset, &value, 4);
        return bytes;
    };
    uint32_t field;
    std::memcpy(&field, good.data() + 0x3d, 4);
    ASSERT_EQ(field, 1u); // grid count
    expectBad(good, "no importable grid");
    expectBad(patched(8, 300), "newer");
    expectBad(patched(8, 100), "predates");
    expectBad(patched(0x39, 0xFFFFFFFFu), "truncated or corrupt");   // file metadata count
    expectBad(patched(0x3d, 0x7FFFFFFFu), "truncated or corrupt");   // grid count
    expectBad(patched(0x3d, 0x80000000u), "corrupt");                // negative grid count
    expectBad(patched(0x41, 0xFFFFFFF0u), "truncated or corrupt");   // grid name length
    expectBad(patched(good.size() - 8, 0x7FFFFFFFu), "truncated or corrupt"); // root tile count
    expectBad(patched(good.size() - 4, 0xFFFFFFFFu), "truncated or corrupt"); // root child count
}

TEST(VdbBadInput, SingularTransformIsReportedNotThrown)
{
    // Found by the fuzzer: a zero scale made OpenVDB throw from inside the grid description.
    std::string bytes = readBytes(kAssets / "gaffer_arnold_fog_sphere_v3.0.vdb");
    const std::string mapName = "UniformScaleTranslateMap";
    const size_t at = bytes.find(mapName);
    ASSERT_NE(at, std::string::npos);
    std::fill(bytes.begin() + long(at + mapName.size()), bytes.begin() + long(at + mapName.size() + 6 * 24), '\0');
    VdbFileInfo info;
    ASSERT_NO_THROW(info = inspectVdbBytes(bytes, "singular.vdb"));
    ASSERT_EQ(info.grids.size(), 1u);
    EXPECT_FALSE(info.grids[0].importable);
    EXPECT_NE(info.grids[0].transform.find("unusable"), std::string::npos) << info.grids[0].transform;
    expectBad(bytes, "transform");
}

TEST(VdbBadInput, BoolBytesOtherThanZeroOrOne)
{
    // Found by the fuzzer: OpenVDB copies bool tile values byte for byte, and a 5 in a bool is undefined
    // behaviour. The bool grid's background sits right after the tree's buffer count.
    std::string bytes = readBytes(kAssets / "generated" / "bool_interior_of_gaffer_ls_sphere.vdb");
    const vdb::FileLayout layout = vdb::parseLayout(bytes, "bool.vdb");
    const size_t background = size_t(layout.grids.at(0).tree.data() - bytes.data()) + 4;
    ASSERT_EQ(bytes[background], '\0');
    bytes[background] = 5;
    expectBad(bytes, "neither 0 nor 1");
}

TEST(VdbBadInput, HalfFloatMetadataCannotDesyncTheReader)
{
    // Found by the fuzzer: OpenVDB takes the half-float flag from the grid's metadata, the layout check
    // from the type name; a file where the two disagree once made OpenVDB read garbage sizes.
    std::string bytes = readBytes(kAssets / "generated" / "ls_sphere_r1_d24_half.vdb");
    const std::string key = "is_saved_as_half_float";
    const size_t at = bytes.find(key);
    ASSERT_NE(at, std::string::npos);
    const size_t value = at + key.size() + 4 + 4 + 4; // type length, "bool", value size
    ASSERT_EQ(bytes.substr(at + key.size() + 4, 4), "bool");
    ASSERT_EQ(bytes[value], '\1');
    bytes[value] = 0;
    const VdbImportResult r = importVdbBytes(bytes, "half.vdb");
    EXPECT_EQ(r.volume.data(), importVdb(kAssets / "generated" / "ls_sphere_r1_d24_half.vdb").volume.data());
}

TEST(VdbBadInput, RandomDamageNeverCrashes)
{
    // Most flips land in compressed values and are caught by blosc or the layout walk; some are harmless.
    // Either way the result is a volume or one Error.
    for (const char* file : {"gaffer_arnold_fog_sphere_v3.0.vdb", "generated/grad_vec3s_zip_plus_ls_sphere_d24.vdb",
                             "generated/ls_sphere_r1_d24_uncompressed.vdb"}) {
        SCOPED_TRACE(file);
        const std::string bytes = readBytes(kAssets / file);
        std::mt19937 rng(42);
        VdbImportOptions options;
        options.maxVoxels = uint64_t(1) << 22;
        for (int i = 0; i < 150; ++i) {
            std::string bad = bytes;
            const int flips = 1 + int(rng() % 6);
            for (int f = 0; f < flips; ++f) bad[rng() % bad.size()] = char(rng());
            try {
                importVdbBytes(bad, "bad.vdb", options);
            } catch (const Error& e) {
                EXPECT_EQ(std::string(e.what()).rfind("bad.vdb", 0), 0u) << e.what();
            }
        }
    }
}

#ifdef VOXEL_TOOL_PATH

struct ToolRun {
    int status = -1;
    std::string out, err;
};

ToolRun runTool(const std::string& args, const std::filesystem::path& dir)
{
    const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string command = std::string(VOXEL_TOOL_PATH) + " " + args + " > " + out.string() + " 2> " + err.string();
    const int raw = std::system(command.c_str());
    ToolRun run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    run.out = readBytes(out);
    run.err = readBytes(err);
    return run;
}

TEST(VoxelCli, InfoAndImport)
{
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("voxel-cli-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string assets = kAssets.string() + "/";

    ToolRun info = runTool("info " + assets + "usd_densityAndHeat_2grids_v5.2.vdb", dir);
    EXPECT_EQ(info.status, 0) << info.err;
    EXPECT_NE(info.out.find("active voxels:   6124"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("[1, 1, 31] -> [23, 23, 72]"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("\"heat\""), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("voxel size:      [0.703377, 0.703377, 0.716455]"), std::string::npos) << info.out;

    const std::string vvol = (dir / "sphere.vvol").string();
    ToolRun import = runTool("import " + assets + "gaffer_ls_sphere_v1.1_half.vdb --out " + vvol, dir);
    EXPECT_EQ(import.status, 0) << import.err;
    EXPECT_EQ(import.err, ""); // no progress line when stderr is not a terminal
    EXPECT_EQ(readNativeVolume(vvol).solidCount(), 903939u);
    ToolRun nativeInfo = runTool("info " + vvol, dir);
    EXPECT_EQ(nativeInfo.status, 0);
    EXPECT_NE(nativeInfo.out.find("119 x 119 x 119 voxels, 903939 solid"), std::string::npos) << nativeInfo.out;

    EXPECT_EQ(runTool("info --help", dir).status, 0);
    EXPECT_EQ(runTool("import --help", dir).status, 0);
    for (const std::string& bad : {"import " + assets + "gaffer_points_ptdata_v3.3.vdb --grid points --out " + vvol,
                                   "import " + assets + "gaffer_ls_sphere_v1.1_half.vdb",
                                   "import " + assets + "gaffer_ls_sphere_v1.1_half.vdb --out " + vvol + " --bogus",
                                   "import " + assets + "gaffer_ls_sphere_v1.1_half.vdb --out " + vvol + " --max-voxels 10",
                                   "info " + assets + "SOURCES.md", "info " + assets + "missing.vdb"}) {
        SCOPED_TRACE(bad);
        const ToolRun run = runTool(bad, dir);
        EXPECT_NE(run.status, 0);
        EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    }
    // The failed imports above left the earlier output as it was.
    EXPECT_EQ(readNativeVolume(vvol).solidCount(), 903939u);
    std::filesystem::remove_all(dir);
}

#endif

#else // no OpenVDB in this build

TEST(VdbImport, BuildsWithoutOpenVdbSayWhy)
{
    EXPECT_FALSE(vdbSupported());
    const std::string error = errorOf([] { importVdb(kAssets / "hsim_empty_density_v10.vdb"); });
    EXPECT_NE(error.find("no OpenVDB support"), std::string::npos) << error;
    EXPECT_TRUE(isVdbFile(kAssets / "hsim_empty_density_v10.vdb"));
}

#endif

} // namespace
} // namespace voxel
