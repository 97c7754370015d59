// Edit commands waiting for the next frame, per target: the game and the tools push, the frame
// takes them in order and hands the world's to the GPU editor (entity targets go to the entity
// system once it exists).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "grid/edit_command.h"

namespace voxel {

class EditQueue {
public:
    // target: "" (or "world") for the world volume, else an entity name.
    void push(const EditCommand& edit, const std::string& target = "");
    // Removes and returns the target's edits in the order they were pushed.
    std::vector<EditCommand> take(const std::string& target = "");
    // Targets that have edits waiting ("" is the world).
    std::vector<std::string> targets() const;
    size_t size(const std::string& target = "") const;
    bool empty() const { return queues_.empty(); }
    void clear() { queues_.clear(); }

private:
    static std::string key(const std::string& target) { return target == "world" ? std::string() : target; }
    std::map<std::string, std::vector<EditCommand>> queues_;
};

} // namespace voxel
