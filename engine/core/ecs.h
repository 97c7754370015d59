// Entity-component registry: generational entity ids, one sparse set of plain-struct components per
// type, views over several component types, and construct/destroy hooks so GPU-side storage (atlas
// space, descriptors) can follow a component's life. Systems are free functions over views.
//
// Structural changes while iterating: destroy() and remove<T>() take effect at once (the id is dead,
// has<T> is false, hooks have run, the index may be reused by create()), but the component's slot is
// only marked as a tombstone while any View is alive; the swap-and-pop that fills it is deferred until
// the outermost View ends. So no entity is skipped or visited twice, whichever entities a callback
// destroys, and references handed to the current callback stay valid across removals. Entities that
// join a view's leading set after the view was made are not visited by it. emplace<T>() inside an
// iteration is allowed, but may reallocate T's array: references to T obtained before it may dangle.
// A registry is not thread-safe; systems that run in parallel need their own synchronisation.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace voxel {

// 32-bit slot index in the low half, 32-bit generation in the high half. A slot's generation rises
// on every destroy, and a slot whose generation is used up is retired for good, so no id ever
// names two entities. The default-constructed Entity is null().
class Entity {
public:
    static constexpr std::uint32_t nullIndex = 0xFFFFFFFFu;
    static constexpr std::uint32_t maxGeneration = 0xFFFFFFFEu; // 0xFFFFFFFF belongs to null()

    constexpr Entity() = default;
    constexpr Entity(std::uint32_t index, std::uint32_t generation)
        : bits_((std::uint64_t(generation) << 32) | index) {}
    static constexpr Entity null() { return Entity(); }
    static constexpr Entity fromBits(std::uint64_t bits) { Entity e; e.bits_ = bits; return e; }

    constexpr std::uint32_t index() const { return std::uint32_t(bits_); }
    constexpr std::uint32_t generation() const { return std::uint32_t(bits_ >> 32); }
    constexpr std::uint64_t bits() const { return bits_; }
    constexpr bool isNull() const { return bits_ == ~std::uint64_t(0); }

    friend constexpr bool operator==(Entity, Entity) = default;
    friend constexpr auto operator<=>(Entity, Entity) = default;

private:
    std::uint64_t bits_ = ~std::uint64_t(0);
};

class Registry;
template <typename... Ts> class View;

namespace detail {

// Ids are dense small integers so a registry can index its storages by them; the counter is shared
// by all registries, and the function-local static makes first use from any thread safe.
inline std::size_t nextComponentTypeId()
{
    static std::atomic<std::size_t> next{0};
    return next.fetch_add(1, std::memory_order_relaxed);
}

template <typename T> std::size_t componentTypeId()
{
    static const std::size_t id = nextComponentTypeId();
    return id;
}

// The type-independent half of a component storage: entity index -> dense position, and the dense
// list of owners. A tombstone is a dense slot whose owner is null().
class SparseSet {
public:
    static constexpr std::uint32_t absent = 0xFFFFFFFFu;

    virtual ~SparseSet() = default;

    std::uint32_t position(Entity e) const noexcept
    {
        const std::uint32_t i = e.index();
        if (i >= sparse_.size()) return absent;
        const std::uint32_t pos = sparse_[i];
        // The owner check rejects stale ids whose index now belongs to a newer entity.
        return pos != absent && dense_[pos] == e ? pos : absent;
    }
    bool contains(Entity e) const noexcept { return position(e) != absent; }
    std::size_t size() const noexcept { return dense_.size() - tombstones_.size(); }
    std::size_t slots() const noexcept { return dense_.size(); } // size() plus tombstones
    Entity ownerAt(std::size_t pos) const noexcept { return dense_[pos]; }
    bool hasTombstones() const noexcept { return !tombstones_.empty(); }

    // Removes e's component, handing it to the destroy hooks; defer keeps the slot as a tombstone.
    virtual void erase(Registry& registry, Entity e, bool defer) = 0;
    // Fills all tombstones by swap-and-pop; only called when no view is alive.
    virtual void compact() = 0;

protected:
    std::vector<std::uint32_t> sparse_;
    std::vector<Entity> dense_;
    std::vector<std::uint32_t> tombstones_;
};

template <typename T> class Storage final : public SparseSet {
public:
    using Hook = std::function<void(Registry&, Entity, T&)>;

    T* find(Entity e) noexcept
    {
        const std::uint32_t pos = position(e);
        return pos == absent ? nullptr : &components_[pos];
    }
    T& at(std::size_t pos) noexcept { return components_[pos]; }

    template <typename... Args> T& insert(Entity e, Args&&... args)
    {
        const std::uint32_t i = e.index();
        if (i >= sparse_.size()) sparse_.resize(std::size_t(i) + 1, absent);
        dense_.push_back(e);
        try {
            if constexpr (std::is_aggregate_v<T>)
                components_.push_back(T{std::forward<Args>(args)...});
            else
                components_.emplace_back(std::forward<Args>(args)...);
        } catch (...) {
            dense_.pop_back();
            throw;
        }
        sparse_[i] = std::uint32_t(dense_.size() - 1);
        return components_.back();
    }

    void erase(Registry& registry, Entity e, bool defer) override
    {
        const std::uint32_t pos = position(e);
        if (pos == absent) return;
        // The hooks get a copy taken out first, so a hook that touches this storage again (even
        // removing or re-adding e's component) sees a consistent state.
        T removed = std::move(components_[pos]);
        sparse_[e.index()] = absent;
        if (defer) {
            dense_[pos] = Entity::null();
            tombstones_.push_back(pos);
        } else {
            fill(pos);
        }
        for (std::size_t h = 0; h < destroyHooks.size(); ++h) destroyHooks[h](registry, e, removed);
    }

    void compact() override
    {
        // Highest first: every slot above the one being filled is then live (or already popped).
        std::sort(tombstones_.begin(), tombstones_.end(), std::greater<>());
        for (const std::uint32_t pos : tombstones_) fill(pos);
        tombstones_.clear();
    }

    // Deques, because push_back keeps references valid even if a hook registers another hook.
    std::deque<Hook> constructHooks;
    std::deque<Hook> destroyHooks;

private:
    void fill(std::uint32_t pos)
    {
        const std::size_t last = dense_.size() - 1;
        if (pos != last) {
            components_[pos] = std::move(components_[last]);
            dense_[pos] = dense_[last];
            sparse_[dense_[pos].index()] = pos;
        }
        components_.pop_back();
        dense_.pop_back();
    }

    std::vector<T> components_;
};

template <typename T, typename... Ts> constexpr bool uniqueTypes()
{
    if constexpr (sizeof...(Ts) == 0) return true;
    else return (!std::is_same_v<std::remove_const_t<T>, std::remove_const_t<Ts>> && ...) && uniqueTypes<Ts...>();
}

} // namespace detail

class Registry {
public:
    // generationLimit below the default only serves tests of slot retirement.
    explicit Registry(std::uint32_t generationLimit = Entity::maxGeneration) : generationLimit_(generationLimit) {}
    // Does not run destroy hooks (what they refer to may be gone by then); call clear() first for that.
    ~Registry() = default;
    Registry(const Registry&) = delete;
    Registry& operator=(const Registry&) = delete;

    Entity create();
    // Runs every destroy hook of e's components, then frees the id. False when e was not valid.
    bool destroy(Entity e);
    bool valid(Entity e) const noexcept
    {
        const std::uint32_t i = e.index();
        return i < slots_.size() && slots_[i].alive && slots_[i].generation == e.generation();
    }
    std::size_t alive() const noexcept { return alive_; }
    // Destroys every entity, hooks included.
    void clear();
    // True while any View is alive (structural removals are then deferred).
    bool iterating() const noexcept { return iterationDepth_ > 0; }

    // Adds a T built from args (brace-initialised for plain structs) and runs T's construct hooks.
    // Throws std::logic_error if e is not valid or already has a T.
    template <typename T, typename... Args> T& emplace(Entity e, Args&&... args);
    template <typename T> T& get(Entity e) { return deref(tryGet<T>(e)); }
    template <typename T> const T& get(Entity e) const { return deref(tryGet<T>(e)); }
    template <typename T> T* tryGet(Entity e)
    {
        auto* s = findStorage<T>();
        return s ? s->find(e) : nullptr;
    }
    template <typename T> const T* tryGet(Entity e) const { return const_cast<Registry*>(this)->tryGet<T>(e); }
    template <typename T> bool has(Entity e) const
    {
        const auto* s = const_cast<Registry*>(this)->findStorage<T>();
        return s && s->contains(e);
    }
    // Runs T's destroy hooks and removes the component. False when e had no T.
    template <typename T> bool remove(Entity e);
    template <typename T> std::size_t size() const
    {
        const auto* s = const_cast<Registry*>(this)->findStorage<T>();
        return s ? s->size() : 0;
    }

    // Hooks take (Registry&, Entity, T&) or (Entity, T&). Construct hooks run right after the
    // component is added; destroy hooks get the removed value, by remove<T>() and by destroy()
    // (during destroy() the entity is already invalid). A construct hook must not emplace further Ts,
    // since that may move the component it was handed.
    template <typename T, typename Fn> void onConstruct(Fn&& fn)
    {
        storage<T>().constructHooks.push_back(wrapHook<std::remove_const_t<T>>(std::forward<Fn>(fn)));
    }
    template <typename T, typename Fn> void onDestroy(Fn&& fn)
    {
        storage<T>().destroyHooks.push_back(wrapHook<std::remove_const_t<T>>(std::forward<Fn>(fn)));
    }

    // Entities that have all of Ts; a const T gives read-only access. The view iterates its smallest
    // set and pins storage layouts while it lives, so keep it short-lived.
    template <typename... Ts> View<Ts...> view();

private:
    template <typename... Ts> friend class View;

    struct Slot {
        std::uint32_t generation = 0;
        bool alive = false;
    };

    // A const T names the same storage as T.
    template <typename T, typename U = std::remove_const_t<T>> detail::Storage<U>* findStorage() noexcept
    {
        const std::size_t id = detail::componentTypeId<U>();
        return id < storages_.size() ? static_cast<detail::Storage<U>*>(storages_[id].get()) : nullptr;
    }
    template <typename T, typename U = std::remove_const_t<T>> detail::Storage<U>& storage()
    {
        const std::size_t id = detail::componentTypeId<U>();
        if (id >= storages_.size()) storages_.resize(id + 1);
        if (!storages_[id]) storages_[id] = std::make_unique<detail::Storage<U>>();
        return static_cast<detail::Storage<U>&>(*storages_[id]);
    }
    template <typename T, typename Fn> static typename detail::Storage<T>::Hook wrapHook(Fn&& fn)
    {
        if constexpr (std::is_invocable_v<Fn&, Registry&, Entity, T&>) {
            return std::forward<Fn>(fn);
        } else {
            static_assert(std::is_invocable_v<Fn&, Entity, T&>, "a hook takes (Registry&, Entity, T&) or (Entity, T&)");
            return [f = std::forward<Fn>(fn)](Registry&, Entity e, T& c) mutable { f(e, c); };
        }
    }
    template <typename T> static T& deref(T* component)
    {
        if (!component) throw std::logic_error("Registry::get: the entity has no such component");
        return *component;
    }
    void eraseComponent(detail::SparseSet& set, Entity e);
    void beginIteration() noexcept { ++iterationDepth_; }
    void endIteration();

    std::vector<Slot> slots_;
    std::vector<std::uint32_t> freeSlots_;
    std::size_t alive_ = 0;
    std::uint32_t generationLimit_;
    std::vector<std::unique_ptr<detail::SparseSet>> storages_; // indexed by component type id
    std::vector<detail::SparseSet*> withTombstones_;
    int iterationDepth_ = 0;
};

template <typename... Ts> class View {
    static_assert(sizeof...(Ts) >= 1, "a view needs at least one component type");
    static_assert(detail::uniqueTypes<Ts...>(), "a view names each component type once");

public:
    View(View&& other) noexcept
        : registry_(std::exchange(other.registry_, nullptr)), storages_(other.storages_), lead_(other.lead_),
          leadSlots_(other.leadSlots_) {}
    View(const View&) = delete;
    View& operator=(const View&) = delete;
    View& operator=(View&&) = delete;
    ~View()
    {
        if (registry_) registry_->endIteration();
    }

    // fn(Entity, Ts&...) or fn(Ts&...), once per entity that has all of Ts when its turn comes.
    template <typename Fn> void each(Fn&& fn) { eachByLead(fn, std::index_sequence_for<Ts...>{}); }

    // Entities visited at most: the size of the leading set when the view was made.
    std::size_t sizeHint() const noexcept { return leadSlots_; }

    // Range-for support: `for (auto [entity, a, b] : registry.view<A, B>())`.
    class Iterator {
    public:
        using value_type = std::tuple<Entity, Ts&...>;
        using difference_type = std::ptrdiff_t;

        Iterator() = default;
        Iterator(const View* view, std::size_t pos) : view_(view), pos_(pos) { settle(); }
        value_type operator*() const { return derefAll(std::index_sequence_for<Ts...>{}); }
        Iterator& operator++()
        {
            ++pos_;
            settle();
            return *this;
        }
        Iterator operator++(int)
        {
            Iterator old = *this;
            ++*this;
            return old;
        }
        bool operator==(const Iterator& other) const noexcept { return pos_ == other.pos_; }

    private:
        // Advances to the next slot whose owner has every component, caching the pointers.
        void settle() { while (pos_ < view_->leadSlots_ && !view_->fetch(pos_, entity_, components_)) ++pos_; }
        template <std::size_t... I> value_type derefAll(std::index_sequence<I...>) const
        {
            return value_type(entity_, *std::get<I>(components_)...);
        }

        const View* view_ = nullptr;
        std::size_t pos_ = 0;
        Entity entity_;
        std::tuple<Ts*...> components_;
    };

    Iterator begin() const { return Iterator(this, 0); }
    Iterator end() const { return Iterator(this, leadSlots_); }

private:
    friend class Registry;

    View(Registry& registry, detail::Storage<std::remove_const_t<Ts>>*... storages)
        : registry_(&registry), storages_(storages...)
    {
        const std::size_t sizes[] = {storages->slots()...};
        for (std::size_t i = 1; i < sizeof...(Ts); ++i)
            if (sizes[i] < sizes[lead_]) lead_ = i;
        leadSlots_ = sizes[lead_];
        registry_->beginIteration();
    }

    template <typename Fn, std::size_t... I> void eachByLead(Fn& fn, std::index_sequence<I...> seq)
    {
        // One loop instantiation per possible leading type, so the lead needs no sparse lookup.
        ((lead_ == I ? (eachLed<I>(fn, seq), 0) : 0), ...);
    }

    template <std::size_t Lead, typename Fn, std::size_t... I> void eachLed(Fn& fn, std::index_sequence<I...>)
    {
        auto* lead = std::get<Lead>(storages_);
        for (std::size_t pos = 0; pos < leadSlots_; ++pos) {
            const Entity e = lead->ownerAt(pos);
            if (e.isNull()) continue; // tombstone: destroyed or removed during this iteration
            // Re-read every pointer per entity: the previous callback may have changed the storages.
            const std::tuple<Ts*...> found{componentFor<Lead, I>(pos, e)...};
            if (!((std::get<I>(found) != nullptr) && ...)) continue;
            if constexpr (std::is_invocable_v<Fn&, Entity, Ts&...>)
                fn(e, *std::get<I>(found)...);
            else
                fn(*std::get<I>(found)...);
        }
    }

    template <std::size_t Lead, std::size_t I> auto* componentFor(std::size_t pos, Entity e) const
    {
        using Component = std::tuple_element_t<I, std::tuple<Ts...>>;
        if constexpr (I == Lead)
            return static_cast<Component*>(&std::get<I>(storages_)->at(pos));
        else
            return static_cast<Component*>(std::get<I>(storages_)->find(e));
    }

    bool fetch(std::size_t pos, Entity& entity, std::tuple<Ts*...>& components) const
    {
        entity = leadSet()->ownerAt(pos);
        if (entity.isNull()) return false;
        return fetchAll(pos, entity, components, std::index_sequence_for<Ts...>{});
    }
    template <std::size_t... I>
    bool fetchAll(std::size_t pos, Entity e, std::tuple<Ts*...>& components, std::index_sequence<I...>) const
    {
        ((std::get<I>(components) = lead_ == I ? static_cast<Ts*>(&std::get<I>(storages_)->at(pos))
                                               : static_cast<Ts*>(std::get<I>(storages_)->find(e))),
         ...);
        return ((std::get<I>(components) != nullptr) && ...);
    }
    const detail::SparseSet* leadSet() const { return leadSetOf(std::index_sequence_for<Ts...>{}); }
    template <std::size_t... I> const detail::SparseSet* leadSetOf(std::index_sequence<I...>) const
    {
        const detail::SparseSet* sets[] = {std::get<I>(storages_)...};
        return sets[lead_];
    }

    Registry* registry_;
    std::tuple<detail::Storage<std::remove_const_t<Ts>>*...> storages_;
    std::size_t lead_ = 0;
    std::size_t leadSlots_ = 0;
};

template <typename T, typename... Args> T& Registry::emplace(Entity e, Args&&... args)
{
    static_assert(!std::is_const_v<T> && !std::is_reference_v<T>, "components are stored as plain values");
    if (!valid(e)) throw std::logic_error("Registry::emplace: the entity is not valid");
    detail::Storage<T>& s = storage<T>();
    if (s.contains(e)) throw std::logic_error("Registry::emplace: the entity already has this component");
    T* component = &s.insert(e, std::forward<Args>(args)...);
    for (std::size_t h = 0; h < s.constructHooks.size(); ++h) {
        s.constructHooks[h](*this, e, *component);
        component = s.find(e); // a hook may have grown or changed the storage
        if (!component) throw std::logic_error("Registry::emplace: a construct hook removed the component");
    }
    return *component;
}

template <typename T> bool Registry::remove(Entity e)
{
    auto* s = findStorage<T>();
    if (!s || !s->contains(e)) return false;
    eraseComponent(*s, e);
    return true;
}

template <typename... Ts> View<Ts...> Registry::view()
{
    return View<Ts...>(*this, &storage<std::remove_const_t<Ts>>()...);
}

} // namespace voxel

template <> struct std::hash<voxel::Entity> {
    std::size_t operator()(voxel::Entity e) const noexcept { return std::hash<std::uint64_t>()(e.bits()); }
};
