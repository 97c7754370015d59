// Non-template half of the entity registry: id slots, entity destruction and deferred compaction.
#include "core/ecs.h"

#include <algorithm>

namespace voxel {

Entity Registry::create()
{
    std::uint32_t index;
    if (!freeSlots_.empty()) {
        index = freeSlots_.back();
        freeSlots_.pop_back();
    } else {
        if (slots_.size() >= Entity::nullIndex) throw std::length_error("Registry::create: out of entity indices");
        index = std::uint32_t(slots_.size());
        slots_.emplace_back();
    }
    Slot& slot = slots_[index];
    slot.alive = true;
    ++alive_;
    return Entity(index, slot.generation);
}

bool Registry::destroy(Entity e)
{
    if (!valid(e)) return false;
    // Dead before the hooks run, so a hook that destroys e again is a harmless no-op.
    slots_[e.index()].alive = false;
    --alive_;
    // By index: a hook may add storages for new component types.
    for (std::size_t i = 0; i < storages_.size(); ++i)
        if (storages_[i] && storages_[i]->contains(e)) eraseComponent(*storages_[i], e);
    Slot& slot = slots_[e.index()];
    if (slot.generation < generationLimit_) {
        ++slot.generation;
        freeSlots_.push_back(e.index());
    }
    // else: the slot is retired; reusing it would hand out an id that was already given once.
    return true;
}

void Registry::clear()
{
    for (std::uint32_t i = 0; i < slots_.size(); ++i)
        if (slots_[i].alive) destroy(Entity(i, slots_[i].generation));
}

void Registry::eraseComponent(detail::SparseSet& set, Entity e)
{
    const bool defer = iterationDepth_ > 0;
    const bool listed = set.hasTombstones();
    set.erase(*this, e, defer);
    if (defer && !listed && set.hasTombstones()) withTombstones_.push_back(&set);
}

void Registry::endIteration()
{
    if (--iterationDepth_ > 0) return;
    for (detail::SparseSet* set : withTombstones_) set->compact();
    withTombstones_.clear();
}

} // namespace voxel
