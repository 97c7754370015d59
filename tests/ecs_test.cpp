// Tests of the entity registry: id reuse and retirement, views over one to three types, structural
// changes while iterating, construct/destroy hooks, and a long random run against a std::map model.
#include "core/ecs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <vector>

namespace voxel {
namespace {

struct Position {
    float x = 0, y = 0, z = 0;
};
struct Velocity {
    float x = 0, y = 0, z = 0;
};
struct Tag {
    int value = 0;
};

TEST(Ecs, NullEntityIsNeverValid)
{
    Registry registry;
    EXPECT_TRUE(Entity().isNull());
    EXPECT_EQ(Entity(), Entity::null());
    EXPECT_FALSE(registry.valid(Entity::null()));
    const Entity e = registry.create();
    EXPECT_FALSE(e.isNull());
    EXPECT_NE(e, Entity::null());
    EXPECT_FALSE(registry.destroy(Entity::null()));
    EXPECT_FALSE(registry.has<Tag>(Entity::null()));
    EXPECT_THROW(registry.emplace<Tag>(Entity::null(), 1), std::logic_error);
}

TEST(Ecs, PacksIndexAndGeneration)
{
    const Entity e(7, 3);
    EXPECT_EQ(e.index(), 7u);
    EXPECT_EQ(e.generation(), 3u);
    EXPECT_EQ(e.bits(), (std::uint64_t(3) << 32) | 7);
    EXPECT_EQ(Entity::fromBits(e.bits()), e);
}

TEST(Ecs, ReusedIndexGetsNewGenerationAndOldIdDies)
{
    Registry registry;
    const Entity first = registry.create();
    registry.emplace<Tag>(first, 11);
    EXPECT_TRUE(registry.destroy(first));
    EXPECT_FALSE(registry.valid(first));
    EXPECT_FALSE(registry.destroy(first)); // a second destroy is a no-op

    const Entity second = registry.create();
    EXPECT_EQ(second.index(), first.index());
    EXPECT_EQ(second.generation(), first.generation() + 1);
    EXPECT_NE(second, first);
    EXPECT_TRUE(registry.valid(second));
    EXPECT_FALSE(registry.valid(first));

    // The stale id reaches nothing of the new entity.
    registry.emplace<Tag>(second, 22);
    EXPECT_FALSE(registry.has<Tag>(first));
    EXPECT_EQ(registry.tryGet<Tag>(first), nullptr);
    EXPECT_THROW(registry.get<Tag>(first), std::logic_error);
    EXPECT_THROW(registry.emplace<Tag>(first, 1), std::logic_error);
    EXPECT_FALSE(registry.remove<Tag>(first));
    EXPECT_FALSE(registry.destroy(first));
    EXPECT_EQ(registry.get<Tag>(second).value, 22);
    EXPECT_EQ(registry.alive(), 1u);
}

TEST(Ecs, SlotWithUsedUpGenerationsIsRetired)
{
    Registry registry(3); // generations 0..3 per slot
    std::set<std::uint64_t> issued;
    for (int i = 0; i < 4; ++i) {
        const Entity e = registry.create();
        EXPECT_EQ(e.index(), 0u);
        EXPECT_TRUE(issued.insert(e.bits()).second);
        registry.destroy(e);
    }
    const Entity fresh = registry.create();
    EXPECT_EQ(fresh.index(), 1u); // slot 0 would have had to repeat a generation
    EXPECT_TRUE(issued.insert(fresh.bits()).second);
    for (const std::uint64_t bits : issued)
        if (bits != fresh.bits()) { EXPECT_FALSE(registry.valid(Entity::fromBits(bits))); }
}

TEST(Ecs, EmplaceGetRemoveAndSizes)
{
    Registry registry;
    const Entity a = registry.create();
    const Entity b = registry.create();
    registry.emplace<Position>(a, 1.0f, 2.0f, 3.0f);
    registry.emplace<Position>(b);
    registry.emplace<Velocity>(b, 4.0f, 0.0f, 0.0f);
    EXPECT_THROW(registry.emplace<Position>(a), std::logic_error);
    EXPECT_EQ(registry.size<Position>(), 2u);
    EXPECT_EQ(registry.size<Velocity>(), 1u);
    EXPECT_EQ(registry.size<Tag>(), 0u);
    EXPECT_EQ(registry.get<Position>(a).y, 2.0f);
    EXPECT_EQ(registry.get<Position>(b).x, 0.0f);
    EXPECT_TRUE(registry.has<Velocity>(b));
    EXPECT_FALSE(registry.has<Velocity>(a));
    EXPECT_EQ(registry.tryGet<Velocity>(a), nullptr);

    registry.get<Position>(a).z = 9.0f;
    const Registry& constRegistry = registry;
    EXPECT_EQ(constRegistry.get<Position>(a).z, 9.0f);
    EXPECT_EQ(registry.get<const Position>(a).z, 9.0f); // const T is the same component as T
    EXPECT_TRUE(registry.has<const Position>(a));
    EXPECT_EQ(registry.size<const Position>(), 2u);

    EXPECT_TRUE(registry.remove<Position>(a)); // swap-and-pop moves b's Position into a's slot
    EXPECT_FALSE(registry.remove<Position>(a));
    EXPECT_EQ(registry.size<Position>(), 1u);
    EXPECT_TRUE(registry.has<Position>(b));
    EXPECT_EQ(registry.get<Velocity>(b).x, 4.0f);
    EXPECT_TRUE(registry.valid(a)); // removing a component keeps the entity
}

// Entity i gets Position if i % 2 == 0, Velocity if i % 3 == 0, Tag if i % 5 == 0.
std::vector<Entity> makeMixedSet(Registry& registry, int count)
{
    std::vector<Entity> entities;
    for (int i = 0; i < count; ++i) {
        const Entity e = registry.create();
        entities.push_back(e);
        if (i % 2 == 0) registry.emplace<Position>(e, float(i), 0.0f, 0.0f);
        if (i % 3 == 0) registry.emplace<Velocity>(e, 0.0f, float(i), 0.0f);
        if (i % 5 == 0) registry.emplace<Tag>(e, i);
    }
    return entities;
}

TEST(Ecs, ViewsOverOneTwoAndThreeTypes)
{
    Registry registry;
    const std::vector<Entity> entities = makeMixedSet(registry, 300);
    auto expected = [&](bool (*want)(int)) {
        std::set<Entity> result;
        for (int i = 0; i < int(entities.size()); ++i)
            if (want(i)) result.insert(entities[i]);
        return result;
    };

    std::set<Entity> seen;
    registry.view<Position>().each([&](Entity e, Position& p) {
        EXPECT_TRUE(seen.insert(e).second);
        EXPECT_EQ(p.x, float(e.index()));
    });
    EXPECT_EQ(seen, expected([](int i) { return i % 2 == 0; }));

    seen.clear();
    registry.view<Position, Velocity>().each([&](Entity e, Position& p, Velocity& v) {
        EXPECT_TRUE(seen.insert(e).second);
        EXPECT_EQ(p.x, v.y);
    });
    EXPECT_EQ(seen, expected([](int i) { return i % 6 == 0; }));

    seen.clear();
    // Tag is the smallest set and leads, whatever order the types are named in.
    auto view = registry.view<Velocity, Tag, const Position>();
    EXPECT_EQ(view.sizeHint(), registry.size<Tag>());
    view.each([&](Entity e, Velocity& v, Tag& t, const Position& p) {
        EXPECT_TRUE(seen.insert(e).second);
        EXPECT_EQ(float(t.value), p.x);
        EXPECT_EQ(v.y, p.x);
    });
    EXPECT_EQ(seen, expected([](int i) { return i % 30 == 0; }));

    // The callback may omit the entity; writes go to the stored components.
    registry.view<Velocity, Tag>().each([](Velocity& v, Tag&) { v.z = 1.0f; });
    for (int i = 0; i < int(entities.size()); ++i)
        if (i % 3 == 0) { EXPECT_EQ(registry.get<Velocity>(entities[i]).z, i % 5 == 0 ? 1.0f : 0.0f); }
}

TEST(Ecs, RangeForWithStructuredBindings)
{
    Registry registry;
    const std::vector<Entity> entities = makeMixedSet(registry, 120);
    std::set<Entity> seen;
    for (auto [e, p, v] : registry.view<Position, Velocity>()) {
        EXPECT_TRUE(seen.insert(e).second);
        EXPECT_EQ(p.x, v.y);
        p.y = 5.0f;
    }
    EXPECT_EQ(seen.size(), 20u); // multiples of 6 below 120
    for (const Entity e : seen) EXPECT_EQ(registry.get<Position>(e).y, 5.0f);

    Registry empty;
    int visits = 0;
    for ([[maybe_unused]] auto [e, t] : empty.view<Tag>()) ++visits;
    EXPECT_EQ(visits, 0);
}

TEST(Ecs, DestroyingWhileIteratingVisitsEveryOtherEntityOnce)
{
    Registry registry;
    std::vector<Entity> entities;
    for (int i = 0; i < 200; ++i) {
        const Entity e = registry.create();
        entities.push_back(e);
        registry.emplace<Position>(e, float(i));
        registry.emplace<Velocity>(e, float(i));
    }
    // Each visit destroys the entity itself when its value is even, and also one entity further
    // ahead in the dense order (not yet visited) and one behind (already visited).
    std::map<Entity, int> visits;
    std::set<Entity> destroyedBeforeTheirTurn;
    auto view = registry.view<Position, Velocity>();
    std::vector<Entity> order;
    view.each([&](Entity e, Position&, Velocity&) { order.push_back(e); });
    std::size_t step = 0;
    view.each([&](Entity e, Position& p, Velocity& v) {
        ++visits[e];
        ASSERT_LT(step, order.size());
        EXPECT_EQ(e, order[step]); // dense order, minus those destroyed ahead of their turn
        EXPECT_FALSE(destroyedBeforeTheirTurn.count(e));
        EXPECT_EQ(p.x, v.x);
        const int value = int(p.x);
        if (step + 7 < order.size() && step % 5 == 0 && registry.valid(order[step + 7])) {
            registry.destroy(order[step + 7]);
            destroyedBeforeTheirTurn.insert(order[step + 7]);
        }
        if (step >= 3 && step % 4 == 0) registry.destroy(order[step - 3]);
        if (value % 2 == 0) {
            registry.destroy(e);
            EXPECT_FALSE(registry.valid(e));
            EXPECT_FALSE(registry.has<Position>(e));
            EXPECT_EQ(p.x, float(value)); // the callback's references outlive the destroy
        }
        ++step;
        while (step < order.size() && destroyedBeforeTheirTurn.count(order[step])) ++step;
    });
    for (const Entity e : entities) {
        EXPECT_EQ(visits.count(e), destroyedBeforeTheirTurn.count(e) ? 0u : 1u);
        if (visits.count(e)) { EXPECT_EQ(visits[e], 1); }
    }
    EXPECT_TRUE(registry.iterating()); // `view` is still alive: slots are tombstones, not yet filled
    EXPECT_LT(registry.size<Position>(), entities.size());

    // A second pass through the same view skips the tombstones.
    std::size_t survivors = 0;
    view.each([&](Entity e, Position& p, Velocity& v) {
        ++survivors;
        EXPECT_TRUE(registry.valid(e));
        EXPECT_EQ(p.x, v.x);
    });
    EXPECT_EQ(survivors, registry.alive());
    EXPECT_EQ(survivors, registry.size<Position>());
}

TEST(Ecs, CompactionAfterTheOutermostViewKeepsComponentsWithTheirEntities)
{
    Registry registry;
    std::vector<Entity> entities;
    for (int i = 0; i < 100; ++i) {
        const Entity e = registry.create();
        entities.push_back(e);
        registry.emplace<Position>(e, float(i));
        if (i % 2) registry.emplace<Tag>(e, i);
    }
    {
        auto outer = registry.view<Position>();
        outer.each([&](Entity e, Position& p) {
            if (int(p.x) % 3 == 0) {
                // Nested view: ending it must not compact while `outer` still iterates.
                registry.view<Tag>().each([&](Entity, Tag&) {});
                registry.destroy(e);
            }
        });
        EXPECT_TRUE(registry.iterating());
    }
    EXPECT_FALSE(registry.iterating());
    for (int i = 0; i < 100; ++i) {
        const Entity e = entities[i];
        EXPECT_EQ(registry.valid(e), i % 3 != 0);
        if (i % 3 == 0) continue;
        EXPECT_EQ(registry.get<Position>(e).x, float(i));
        EXPECT_EQ(registry.has<Tag>(e), i % 2 == 1);
        if (i % 2) { EXPECT_EQ(registry.get<Tag>(e).value, i); }
    }
    EXPECT_EQ(registry.size<Position>(), registry.alive());
    // Compacted: a new view sees no tombstone slots.
    EXPECT_EQ(registry.view<Position>().sizeHint(), registry.size<Position>());
    EXPECT_EQ(registry.view<Tag>().sizeHint(), registry.size<Tag>());
    std::size_t visited = 0;
    registry.view<Position>().each([&](Position&) { ++visited; });
    EXPECT_EQ(visited, registry.alive());
}

TEST(Ecs, SingleTypeViewSkipsWhatWasDestroyedAhead)
{
    for (const bool rangeFor : {false, true}) {
        SCOPED_TRACE(rangeFor ? "range-for" : "each");
        Registry registry;
        for (int i = 0; i < 100; ++i) registry.emplace<Tag>(registry.create(), i);
        std::vector<Entity> order;
        registry.view<Tag>().each([&](Entity e, Tag&) { order.push_back(e); });
        std::set<Entity> killed;
        std::set<Entity> visited;
        std::size_t position = 0;
        auto visit = [&](Entity e, Tag& tag) {
            while (killed.count(order[position])) ++position;
            EXPECT_EQ(e, order[position]);
            EXPECT_TRUE(visited.insert(e).second);
            EXPECT_FALSE(killed.count(e));
            if (tag.value % 3 == 0 && position + 1 < order.size()) {
                registry.destroy(order[position + 1]);
                killed.insert(order[position + 1]);
            }
            ++position;
        };
        if (rangeFor) {
            for (auto [e, tag] : registry.view<Tag>()) visit(e, tag);
        } else {
            registry.view<Tag>().each(visit);
        }
        EXPECT_EQ(visited.size() + killed.size(), 100u);
        EXPECT_EQ(registry.size<Tag>(), visited.size());
        EXPECT_EQ(registry.view<Tag>().sizeHint(), visited.size());
    }
}

TEST(Ecs, CreatingAndRemovingWhileIterating)
{
    Registry registry;
    for (int i = 0; i < 50; ++i) {
        const Entity e = registry.create();
        registry.emplace<Position>(e, float(i));
        registry.emplace<Velocity>(e, float(i));
    }
    std::set<Entity> visited;
    std::set<Entity> spawned;
    registry.view<Position, Velocity>().each([&](Entity e, Position& p, Velocity&) {
        EXPECT_TRUE(visited.insert(e).second);
        EXPECT_FALSE(spawned.count(e)); // entities made during the pass join the next one
        const int value = int(p.x);
        // Enough new entities to reallocate both arrays; p is not used after this.
        for (int k = 0; k < 3; ++k) {
            const Entity child = registry.create();
            registry.emplace<Position>(child, 1000.0f + value);
            registry.emplace<Velocity>(child, 1000.0f + value);
            spawned.insert(child);
        }
        if (value % 2) registry.remove<Velocity>(e);
    });
    EXPECT_EQ(visited.size(), 50u);
    EXPECT_EQ(registry.size<Position>(), 200u);
    EXPECT_EQ(registry.size<Velocity>(), 175u);
    std::size_t pairs = 0;
    registry.view<Position, Velocity>().each([&](Entity e, Position& p, Velocity& v) {
        ++pairs;
        EXPECT_EQ(p.x, v.x);
        EXPECT_TRUE(spawned.count(e) || int(p.x) % 2 == 0);
    });
    EXPECT_EQ(pairs, 175u);
}

TEST(Ecs, HooksFollowEveryComponentLife)
{
    Registry registry;
    std::vector<std::pair<Entity, int>> constructed;
    std::vector<std::pair<Entity, int>> destroyed;
    registry.onConstruct<Tag>([&](Registry& r, Entity e, Tag& t) {
        EXPECT_TRUE(r.has<Tag>(e));
        constructed.emplace_back(e, t.value);
    });
    registry.onDestroy<Tag>([&](Entity e, Tag& t) { destroyed.emplace_back(e, t.value); });
    int positionsDestroyed = 0;
    registry.onDestroy<Position>([&](Registry& r, Entity e, Position&) {
        EXPECT_FALSE(r.has<Position>(e));
        ++positionsDestroyed;
    });

    const Entity a = registry.create();
    const Entity b = registry.create();
    const Entity c = registry.create();
    registry.emplace<Tag>(a, 1);
    registry.emplace<Tag>(b, 2);
    registry.emplace<Tag>(c, 3);
    registry.emplace<Position>(b);
    ASSERT_EQ(constructed.size(), 3u);
    EXPECT_EQ(constructed[1], std::make_pair(b, 2));

    EXPECT_TRUE(registry.remove<Tag>(a));
    EXPECT_FALSE(registry.remove<Tag>(a)); // nothing left: no hook
    ASSERT_EQ(destroyed.size(), 1u);
    EXPECT_EQ(destroyed[0], std::make_pair(a, 1));

    registry.destroy(b); // both of b's components report
    ASSERT_EQ(destroyed.size(), 2u);
    EXPECT_EQ(destroyed[1], std::make_pair(b, 2));
    EXPECT_EQ(positionsDestroyed, 1);

    registry.view<Tag>().each([&](Entity e, Tag&) { registry.destroy(e); }); // deferred slots, hooks at once
    ASSERT_EQ(destroyed.size(), 3u);
    EXPECT_EQ(destroyed[2], std::make_pair(c, 3));

    const Entity d = registry.create();
    registry.emplace<Tag>(d, 4);
    registry.clear();
    ASSERT_EQ(destroyed.size(), 4u);
    EXPECT_EQ(destroyed[3], std::make_pair(d, 4));
    EXPECT_EQ(registry.alive(), 0u);
    EXPECT_EQ(registry.size<Tag>(), 0u);
}

TEST(Ecs, HooksMayChangeTheRegistry)
{
    // A destroy hook that destroys a linked entity, as debris cleanup would.
    Registry registry;
    std::map<Entity, Entity> partner;
    registry.onDestroy<Tag>([&](Registry& r, Entity e, Tag&) {
        if (partner.count(e)) r.destroy(partner[e]);
    });
    std::vector<Entity> entities;
    for (int i = 0; i < 40; ++i) {
        entities.push_back(registry.create());
        registry.emplace<Tag>(entities.back(), i);
    }
    for (int i = 0; i < 40; i += 2) {
        partner[entities[i]] = entities[i + 1];
        partner[entities[i + 1]] = entities[i];
    }
    int visits = 0;
    registry.view<Tag>().each([&](Entity e, Tag&) {
        ++visits;
        registry.destroy(e);
    });
    EXPECT_EQ(visits, 20); // each visit takes its partner along, which is then not visited
    EXPECT_EQ(registry.alive(), 0u);
    EXPECT_EQ(registry.size<Tag>(), 0u);
}

// A long random run with nested iteration, cross-checked against a plain model after every step.
TEST(Ecs, RandomOperationsMatchAMapModel)
{
    struct Model {
        std::optional<int> position, velocity, tag;
    };
    Registry registry;
    std::map<Entity, Model> model;
    std::vector<Entity> dead;
    std::set<std::uint64_t> everIssued;
    std::mt19937 rng(1234);
    auto pick = [&]() {
        auto it = model.begin();
        std::advance(it, std::uniform_int_distribution<std::size_t>(0, model.size() - 1)(rng));
        return it->first;
    };
    int constructs = 0, destroys = 0;
    registry.onConstruct<Velocity>([&](Entity, Velocity&) { ++constructs; });
    registry.onDestroy<Velocity>([&](Entity e, Velocity& v) {
        ++destroys;
        EXPECT_EQ(model.at(e).velocity, int(v.x));
    });
    int expectedConstructs = 0, expectedDestroys = 0;
    auto kill = [&](Entity e) {
        if (model.at(e).velocity) ++expectedDestroys;
        EXPECT_TRUE(registry.destroy(e));
        model.erase(e);
        dead.push_back(e);
    };

    for (int step = 0; step < 20000; ++step) {
        const int op = std::uniform_int_distribution<int>(0, 9)(rng);
        if (op <= 2 || model.empty()) {
            const Entity e = registry.create();
            EXPECT_TRUE(everIssued.insert(e.bits()).second) << "id issued twice";
            model[e] = {};
        } else if (op == 3) {
            kill(pick());
        } else if (op == 4) {
            const int value = int(rng() % 1000);
            const Entity e = pick();
            Model& m = model[e];
            if (!m.position) { registry.emplace<Position>(e, float(value)); m.position = value; }
            else if (!m.velocity) { registry.emplace<Velocity>(e, float(value)); m.velocity = value; ++expectedConstructs; }
            else if (!m.tag) { registry.emplace<Tag>(e, value); m.tag = value; }
        } else if (op == 5) {
            const Entity e = pick();
            Model& m = model[e];
            const bool hadVelocity = m.velocity.has_value();
            EXPECT_EQ(registry.remove<Velocity>(e), hadVelocity);
            if (hadVelocity) ++expectedDestroys;
            m.velocity.reset();
            EXPECT_EQ(registry.remove<Tag>(e), m.tag.has_value());
            m.tag.reset();
        } else if (op == 6 && !dead.empty()) {
            const Entity stale = dead[rng() % dead.size()];
            EXPECT_FALSE(registry.valid(stale));
            EXPECT_FALSE(registry.destroy(stale));
            EXPECT_FALSE(registry.has<Position>(stale));
        } else if (op == 7) {
            // Iterate, destroying some visited and some unvisited entities and spawning new ones.
            std::set<Entity> visited;
            std::set<Entity> killedAhead;
            std::set<Entity> spawned;
            registry.view<Position, Velocity>().each([&](Entity e, Position& p, Velocity& v) {
                EXPECT_TRUE(visited.insert(e).second);
                EXPECT_FALSE(killedAhead.count(e) || spawned.count(e));
                EXPECT_EQ(model.at(e).position, int(p.x));
                EXPECT_EQ(model.at(e).velocity, int(v.x));
                const unsigned roll = rng() % 8;
                if (roll == 0) {
                    kill(e);
                } else if (roll == 1 && model.size() > 1) {
                    const Entity other = pick();
                    if (other != e) {
                        if (!visited.count(other)) killedAhead.insert(other);
                        kill(other);
                    }
                } else if (roll == 2) {
                    const Entity child = registry.create();
                    EXPECT_TRUE(everIssued.insert(child.bits()).second);
                    registry.emplace<Position>(child, 7.0f);
                    registry.emplace<Velocity>(child, 7.0f);
                    model[child] = {7, 7, std::nullopt};
                    ++expectedConstructs;
                    spawned.insert(child);
                }
            });
            for (const auto& [e, m] : model)
                if (m.position && m.velocity && !spawned.count(e)) { EXPECT_TRUE(visited.count(e)); }
        }

        if (step % 97 == 0 || op == 7) {
            std::size_t positions = 0, velocities = 0, tags = 0;
            for (const auto& [e, m] : model) {
                ASSERT_TRUE(registry.valid(e));
                ASSERT_EQ(registry.has<Position>(e), m.position.has_value());
                ASSERT_EQ(registry.has<Velocity>(e), m.velocity.has_value());
                ASSERT_EQ(registry.has<Tag>(e), m.tag.has_value());
                if (m.position) { ASSERT_EQ(registry.get<Position>(e).x, float(*m.position)); }
                if (m.velocity) { ASSERT_EQ(registry.get<Velocity>(e).x, float(*m.velocity)); }
                if (m.tag) { ASSERT_EQ(registry.get<Tag>(e).value, *m.tag); }
                positions += m.position.has_value();
                velocities += m.velocity.has_value();
                tags += m.tag.has_value();
            }
            ASSERT_EQ(registry.alive(), model.size());
            ASSERT_EQ(registry.size<Position>(), positions);
            ASSERT_EQ(registry.size<Velocity>(), velocities);
            ASSERT_EQ(registry.size<Tag>(), tags);
            ASSERT_EQ(registry.view<Velocity>().sizeHint(), velocities); // no tombstone left behind
            std::size_t triples = 0;
            registry.view<Tag, Velocity, Position>().each([&](Entity e, Tag&, Velocity&, Position&) {
                ++triples;
                ASSERT_TRUE(model.at(e).tag && model.at(e).velocity && model.at(e).position);
            });
            ASSERT_EQ(triples, std::size_t(std::count_if(model.begin(), model.end(), [](const auto& entry) {
                          return entry.second.tag && entry.second.velocity && entry.second.position;
                      })));
        }
    }
    EXPECT_EQ(constructs, expectedConstructs);
    EXPECT_EQ(destroys, expectedDestroys);
    EXPECT_GT(dead.size(), 1000u);
}

} // namespace
} // namespace voxel
