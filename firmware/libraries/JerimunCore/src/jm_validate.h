// jm_validate: the arm's own check of a pose and of a straight joint-space motion, the same
// rules as the Python validator (jerimun/safety.py + jerimun/collision.py), on the geometry and
// calibration generated into jm_config.h from jerimun/data/*.json.
//
// A pose is valid when every joint is within its calibrated limits, every capsule not fixed to
// the bench stays clearance_mm above it with its whole radius, and every checked pair of
// capsules stays clearance_mm apart surface to surface.
//
//   float q[5] = {0, 0, 0, 0, 0};            // tenths of a degree
//   char why[24];
//   if (!jm::pose_ok(q, why, sizeof why)) ... // why: "bench gripper z=-12", "j3 limit", ...
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "jm_protocol.h"

namespace jm {

// Reach r and height z (mm) of the five joint origins (base, shoulder, elbow, wrist, tool) in
// the arm's plane, for q in tenths of a degree.
void plane_points(const float q[kJoints], float r[5], float z[5]);
// Distance (mm) between segments AB and CD in a plane (Ericson 5.1.9, as collision.py).
float segment_distance(float ax, float az, float bx, float bz, float cx, float cz, float dx,
                       float dz);
bool pose_ok(const float q[kJoints], char *why, size_t cap);
// safety.path_samples: how many steps the straight motion q0 -> q1 is cut into.
uint32_t path_samples(const float q0[kJoints], const float q1[kJoints]);
bool path_ok(const float q0[kJoints], const float q1[kJoints], char *why, size_t cap);

}  // namespace jm
