// The camera's basis and pixel rays in double precision (docs/scene-format.md's convention); Camera
// and RenderSettings themselves are public types (include/voxel/types.h).
#pragma once
#include <glm/glm.hpp>

#include "voxel/types.h"

namespace voxel {

struct CameraBasis {
    glm::dvec3 forward, right, up; // unit vectors
    double tanHalfFov;
};

inline CameraBasis cameraBasis(const Camera& camera)
{
    CameraBasis b;
    b.forward = glm::normalize(glm::dvec3(camera.lookAt) - glm::dvec3(camera.position));
    b.right = glm::normalize(glm::cross(b.forward, glm::dvec3(0.0, 1.0, 0.0)));
    b.up = glm::cross(b.right, b.forward);
    b.tanHalfFov = glm::tan(glm::radians(double(camera.fovDeg)) * 0.5);
    return b;
}

// The unit direction of the ray through pixel (x, y) (y = 0 the top row), in double precision.
inline glm::dvec3 pixelRay(const CameraBasis& b, int x, int y, int width, int height)
{
    double u = ((x + 0.5) / width * 2.0 - 1.0) * b.tanHalfFov * double(width) / double(height);
    double v = (1.0 - (y + 0.5) / height * 2.0) * b.tanHalfFov;
    return glm::normalize(b.forward + u * b.right + v * b.up);
}

} // namespace voxel
