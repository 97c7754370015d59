// `voxel bench` suite "ecs": cost per entity of the registry's hot paths (a two-component view
// through each() and range-for, creation with components, destruction) and of atlas allocation.
// Timed with std::chrono so the benchmark binary needs no benchmark library.
#include "core/ecs.h"
#include "core/log.h"
#include "core/range_allocator.h"
#include "world/gpu_entities.h"
#include "tools/bench.h"

#include <algorithm>
#include <chrono>
#include <random>

namespace voxel::tools {

namespace {

// Shaped like the engine's movable-object components: position + rotation quaternion, and linear
// + angular velocity.
struct BenchTransform {
    float position[3] = {0, 0, 0};
    float rotation[4] = {1, 0, 0, 0};
};
struct BenchVelocity {
    float linear[3] = {0, 0, 0};
    float angular[3] = {0, 0, 0};
};

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Best of several passes, each of `work` items, repeating until about `budget` seconds are spent.
template <typename Pass> double bestNsPerItem(std::size_t work, double budget, Pass&& pass)
{
    double best = 1e300;
    const Clock::time_point begin = Clock::now();
    for (int rep = 0; rep < 3 || (secondsSince(begin) < budget && rep < 200); ++rep) {
        const Clock::time_point start = Clock::now();
        pass();
        best = std::min(best, secondsSince(start));
    }
    return best * 1e9 / double(work);
}

void integrate(BenchTransform& t, const BenchVelocity& v, float dt)
{
    for (int i = 0; i < 3; ++i) t.position[i] += v.linear[i] * dt;
    t.rotation[1] += 0.5f * v.angular[0] * dt; // small-angle quaternion step; no renormalisation here
    t.rotation[2] += 0.5f * v.angular[1] * dt;
    t.rotation[3] += 0.5f * v.angular[2] * dt;
}

void populate(Registry& registry, std::size_t count)
{
    for (std::size_t i = 0; i < count; ++i) {
        const Entity e = registry.create();
        registry.emplace<BenchTransform>(e);
        registry.emplace<BenchVelocity>(e, BenchVelocity{{1, float(i % 7), 0}, {0, 0.1f, 0}});
    }
}

void benchRegistry(std::size_t count, double budget, std::vector<BenchRow>& rows)
{
    const std::string detail = std::to_string(count) + " entities, 28+24 byte components";
    const std::string size = count >= 1000000 ? std::to_string(count / 1000000) + "M" : std::to_string(count / 1000) + "k";

    Registry registry;
    populate(registry, count);
    constexpr float dt = 1.0f / 60.0f;
    const double each = bestNsPerItem(count, budget, [&] {
        registry.view<BenchTransform, const BenchVelocity>().each(
            [](BenchTransform& t, const BenchVelocity& v) { integrate(t, v, dt); });
    });
    rows.push_back({"ecs", "view<2>.each " + size, each, "ns/entity", detail});

    const double rangeFor = bestNsPerItem(count, budget, [&] {
        for (auto [e, t, v] : registry.view<BenchTransform, const BenchVelocity>()) integrate(t, v, dt);
    });
    rows.push_back({"ecs", "view<2> range-for " + size, rangeFor, "ns/entity", detail});

    // Every other entity without a velocity: the view leads with the smaller set and looks up the other.
    std::size_t removed = 0;
    for (auto [e, v] : registry.view<BenchVelocity>())
        if (e.index() % 2 && registry.remove<BenchVelocity>(e)) ++removed;
    const double sparse = bestNsPerItem(count - removed, budget, [&] {
        registry.view<BenchTransform, const BenchVelocity>().each(
            [](BenchTransform& t, const BenchVelocity& v) { integrate(t, v, dt); });
    });
    rows.push_back({"ecs", "view<2>.each half-matching " + size, sparse, "ns/match",
                    std::to_string(count - removed) + " of " + std::to_string(count) + " entities match"});

    float checksum = 0;
    registry.view<const BenchTransform>().each([&](const BenchTransform& t) { checksum += t.position[0]; });
    logDebug("ecs bench checksum ", checksum);

    // Creation into a fresh registry (growth and first-touch page faults included), destruction in
    // creation order, then creation again into the freed slots: the steady state of a running game.
    double createFresh = 1e300, destroy = 1e300, createReused = 1e300;
    const Clock::time_point begin = Clock::now();
    for (int rep = 0; rep < 3 || (secondsSince(begin) < budget && rep < 20); ++rep) {
        Registry fresh;
        std::vector<Entity> entities;
        entities.reserve(count);
        auto createAll = [&] {
            entities.clear();
            const Clock::time_point start = Clock::now();
            for (std::size_t i = 0; i < count; ++i) {
                const Entity e = fresh.create();
                fresh.emplace<BenchTransform>(e);
                fresh.emplace<BenchVelocity>(e);
                entities.push_back(e);
            }
            return secondsSince(start);
        };
        createFresh = std::min(createFresh, createAll());
        Clock::time_point start = Clock::now();
        for (const Entity e : entities) fresh.destroy(e);
        destroy = std::min(destroy, secondsSince(start));
        createReused = std::min(createReused, createAll());
    }
    const double perEntity = 1e9 / double(count);
    rows.push_back({"ecs", "create+2 components fresh " + size, createFresh * perEntity, "ns/entity", detail});
    rows.push_back({"ecs", "create+2 components reused " + size, createReused * perEntity, "ns/entity",
                    detail + ", into freed slots"});
    rows.push_back({"ecs", "destroy with 2 components " + size, destroy * perEntity, "ns/entity", detail});
}

// Entity-like churn in a 2^20-brick atlas held at half load: one release plus one allocation.
void benchAllocator(double budget, std::vector<BenchRow>& rows)
{
    constexpr std::uint32_t capacity = 1u << 20;
    RangeAllocator pool(capacity);
    std::mt19937 rng(5);
    auto bricks = [&]() {
        const std::uint32_t edge = 2 + rng() % 7;
        return edge * edge * edge;
    };
    std::vector<Allocation> live;
    while (pool.usedUnits() < capacity / 2) live.push_back(*pool.allocate(bricks()));
    constexpr std::size_t pairs = 100000;
    const double ns = bestNsPerItem(pairs, budget, [&] {
        for (std::size_t i = 0; i < pairs; ++i) {
            const std::size_t victim = rng() % live.size();
            pool.release(live[victim]);
            if (const auto got = pool.allocate(bricks())) live[victim] = *got;
            else { live[victim] = live.back(); live.pop_back(); }
        }
    });
    rows.push_back({"ecs", "atlas release+allocate", ns, "ns/pair",
                    std::to_string(live.size()) + " live, " + std::to_string(pool.freeBlockCount()) +
                        " free blocks, largest " + std::to_string(pool.largestFreeBlock()) + " of " +
                        std::to_string(pool.freeUnits()) + " free bricks"});
}

// The entity BVH is rebuilt on the CPU every frame: its build time is part of every frame's CPU cost.
void benchBvhBuild(std::vector<BenchRow>& rows)
{
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int count : {1000, 10000}) {
        std::vector<EntityBox> byId(static_cast<size_t>(count)), boxes;
        for (int i = 0; i < count; ++i) {
            glm::vec3 centre = glm::vec3(u(rng), u(rng), u(rng)) * 512.0f, half = glm::vec3(8.0f + 24.0f * u(rng));
            byId[size_t(i)].lo = centre - half;
            byId[size_t(i)].hi = centre + half;
            byId[size_t(i)].id = i;
        }
        EntityBvh bvh;
        EntityBvhBuilder builder;
        std::vector<double> ms;
        for (int run = 0; run < 15; ++run) {
            boxes = byId;
            auto start = std::chrono::steady_clock::now();
            builder.build(boxes, bvh);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        }
        std::sort(ms.begin(), ms.end());
        rows.push_back({"ecs", "entity BVH build " + std::to_string(count), ms[7], "ms",
                        "binned SAH, one core, median of 15, " + std::to_string(bvh.nodes.size()) + " nodes, depth " + std::to_string(bvh.depth)});
    }
}

} // namespace

void benchEcs(const BenchOptions& options, std::vector<BenchRow>& rows)
{
    const double budget = options.quick ? 0.05 : 0.5;
    const std::vector<std::size_t> counts = options.quick ? std::vector<std::size_t>{10000, 100000}
                                                          : std::vector<std::size_t>{100000, 1000000};
    for (const std::size_t count : counts) benchRegistry(count, budget, rows);
    benchAllocator(budget, rows);
    benchBvhBuild(rows);
}

} // namespace voxel::tools
