// GpuPicker and pickCpu.
#include "edit/picker.h"

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/log.h"
#include "edit/gpu_edit_support.h"
#include "edit_types.h"
#include "grid/cpu_raycaster.h"
#include "shaders/pick_comp.h"

namespace voxel {
namespace {

struct PickPush {
    uint32_t rayCount;
    uint32_t useOctree;
    uint32_t entitySlots;
};

} // namespace

GpuPicker::GpuPicker(gpu::Context& context, GpuWorld& world, const GpuEntityPool* entities)
    : context_(context), world_(world), entities_(entities)
{
    info_ = edit_gpu::makeOctreeInfoBuffer(context, world);
    using T = VkDescriptorType;
    const T sb = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    pipeline_ = gpu::ComputePipeline(context, {spirv_pick, {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, sb, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, sb, sb, sb, sb, sb},
                                               sizeof(PickPush), "pick"});
    if (!entities_) noEntities_ = gpu::Buffer(context, {sizeof(gpu::EntityRecord)});
    images_[0] = &world.current();
    images_[1] = world.doubleBuffered() ? &world.next() : &world.current();
}

std::vector<PickResult> GpuPicker::pick(std::span<const PickRequest> rays, bool useOctree)
{
    std::vector<PickResult> results(rays.size());
    if (rays.empty()) return results;
    std::vector<gpu::PickRay> packed(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
        const PickRequest& r = rays[i];
        require(std::isfinite(r.origin.x) && std::isfinite(r.origin.y) && std::isfinite(r.origin.z), "pick: origin must be finite");
        require(std::isfinite(r.direction.x) && std::isfinite(r.direction.y) && std::isfinite(r.direction.z) && glm::dot(r.direction, r.direction) > 0.0f,
                "pick: direction must be finite and not zero");
        packed[i].origin = glm::vec4(r.origin, 0.0f);
        packed[i].direction = glm::vec4(r.direction, r.maxDistance);
    }
    bool grown = edit_gpu::ensureHostBuffer(context_, rays_, packed.size() * sizeof(gpu::PickRay), "pick rays");
    grown |= edit_gpu::ensureHostBuffer(context_, hits_, packed.size() * sizeof(gpu::PickHit), "pick hits");
    if (grown || !setsValid_) {
        for (int parity = 0; parity < 2; ++parity) {
            sets_[size_t(parity)] = gpu::DescriptorSet(context_, pipeline_);
            sets_[size_t(parity)].bind(0, *images_[size_t(parity)]).bind(1, world_.octreeCounts()).bind(2, info_).bind(3, rays_).bind(4, hits_);
            if (entities_)
                sets_[size_t(parity)].bind(5, entities_->records()).bind(6, entities_->voxels()).bind(7, entities_->counts());
            else
                sets_[size_t(parity)].bind(5, noEntities_).bind(6, noEntities_).bind(7, noEntities_);
        }
        setsValid_ = true;
    }
    std::memcpy(rays_.mapped(), packed.data(), packed.size() * sizeof(gpu::PickRay));
    const int parity = &world_.current() == images_[0] ? 0 : 1;
    PickPush push{uint32_t(packed.size()), useOctree ? 1u : 0u, entities_ ? entities_->slotCount() : 0u};
    context_.submitAndWait([&](VkCommandBuffer cmd) {
        gpu::computeBarrier(cmd);
        pipeline_.bind(cmd, sets_[size_t(parity)].handle());
        pipeline_.pushConstants(cmd, &push, sizeof(push));
        vkCmdDispatch(cmd, uint32_t((packed.size() + PICK_GROUP - 1) / PICK_GROUP), 1, 1);
        edit_gpu::hostReadBarrier(cmd);
    });
    const gpu::PickHit* hits = static_cast<const gpu::PickHit*>(hits_.mapped());
    for (size_t i = 0; i < rays.size(); ++i) {
        PickResult& r = results[i];
        r.hit = hits[i].voxel.w != 0;
        if (!r.hit) continue;
        r.voxel = glm::ivec3(hits[i].voxel);
        r.normal = glm::ivec3(hits[i].normal);
        r.material = MaterialId(hits[i].normal.w);
        r.distance = double(hits[i].distance.x);
        r.entity = hits[i].volume.x;
    }
    return results;
}

PickResult pickCpu(const VoxelVolume& world, glm::dvec3 origin, glm::dvec3 direction, double maxDistance, const std::vector<CpuEntity>& entities)
{
    auto finite = [](glm::dvec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    require(finite(origin) && finite(direction) && glm::dot(direction, direction) > 0.0,
            "pick: origin and direction must be finite and the direction not zero");
    int entity = -1;
    const CpuHit hit = traceSceneCpu(world, entities, origin, glm::normalize(direction), &entity, maxDistance);
    PickResult r;
    r.entity = entity;
    r.hit = hit.hit;
    if (!hit.hit) return r;
    r.voxel = hit.voxel;
    r.normal = hit.normal;
    r.distance = hit.t;
    r.material = hit.material;
    return r;
}

} // namespace voxel
