// Pinhole camera and the render settings of one frame, with the DESIGN.md convention for pixel rays.
#pragma once
#include <glm/glm.hpp>

namespace voxel {

struct Camera {
    glm::vec3 position{64.0f, 90.0f, -60.0f};
    glm::vec3 lookAt{64.0f, 30.0f, 64.0f};
    float fovDeg = 60.0f;
};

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

struct RenderSettings {
    int width = 320;
    int height = 240;
    int reflections = 1;
    bool medianFilter = false;
    bool useOctree = true;
    bool shadows = true;
    // Octree mode only: the start passes bound where primary rays may first meet the world (GPUs: the
    // surface splat, plus the beam pass for frames with entities from 500 K pixels up; lavapipe: the
    // beam pass). False: every ray walks from the camera (the bench's "octree without beam" row).
    bool beam = true;
    glm::vec3 sunDirection{0.3f, 1.0f, 0.2f}; // towards the sun
    float ambient = 0.3f;
};

} // namespace voxel
