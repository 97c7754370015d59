// Recorded input: a JSON list of events, each the parts of one frame's Input (camera placement,
// movement, look, a tool and where it is used), played back frame by frame; a live session's input
// is saved in the same form.
//
//   {"events": [{"frame": 0, "camera": {"position": [256, 200, -80], "look_at": [256, 100, 256]}},
//               {"frame": 10, "frames": 30, "move": [0, 0, 1]},
//               {"frame": 45, "tool": "carve", "use": [0.5, 0.6]},
//               {"frame": 50, "tool": "place", "material": 3, "use": [0.4, 0.6]}]}
#pragma once
#include <filesystem>
#include <map>
#include <vector>

#include "game/sandbox.h"

namespace voxel::game {

class Script {
public:
    // Throws voxel::Error naming the file and the event's key for bad input.
    static Script load(const std::filesystem::path& file);

    // The input of `frame` (empty when no event covers it).
    Input input(int frame) const;
    int lastFrame() const { return frames_.empty() ? -1 : frames_.rbegin()->first; }

    // Records one live frame's input (frames without any input are left out).
    void record(int frame, const Input& input);
    void save(const std::filesystem::path& file) const;

private:
    std::map<int, Input> frames_;
};

} // namespace voxel::game
