// Entity-targeted edits.
#include "edit/entity_edits.h"

#include "core/error.h"
#include "core/log.h"
#include "grid/components.h"

namespace voxel {

Entity findEntity(Registry& registry, const std::string& name)
{
    Entity found = Entity::null();
    registry.view<EntityName>().each([&](Entity e, EntityName& n) {
        if (n.name == name) found = e;
    });
    return found;
}

int64_t applyEntityEdit(Registry& registry, const std::string& name, const EditCommand& edit, const std::string& context)
{
    Entity e = findEntity(registry, name);
    require(!e.isNull(), concat(context, ": target \"", name, "\" names no entity"));
    VoxelBody* body = registry.tryGet<VoxelBody>(e);
    require(body != nullptr, concat(context, ": target \"", name, "\" has no voxel body"));
    body->dirty = true;
    return applyEdit(body->volume, edit);
}

} // namespace voxel
