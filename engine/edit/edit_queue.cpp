// EditQueue: per-target FIFO lists of edit commands.
#include "edit/edit_queue.h"

namespace voxel {

void EditQueue::push(const EditCommand& edit, const std::string& target) { queues_[key(target)].push_back(edit); }

std::vector<EditCommand> EditQueue::take(const std::string& target)
{
    auto it = queues_.find(key(target));
    if (it == queues_.end()) return {};
    std::vector<EditCommand> edits = std::move(it->second);
    queues_.erase(it);
    return edits;
}

std::vector<std::string> EditQueue::targets() const
{
    std::vector<std::string> names;
    for (const auto& [name, edits] : queues_)
        if (!edits.empty()) names.push_back(name);
    return names;
}

size_t EditQueue::size(const std::string& target) const
{
    auto it = queues_.find(key(target));
    return it == queues_.end() ? 0 : it->second.size();
}

} // namespace voxel
