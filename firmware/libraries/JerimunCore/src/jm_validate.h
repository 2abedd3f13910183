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

// path_ok a few pose evaluations at a time, so the arm can start a motion on the stretch
// already proven and check the rest as it goes (jm_slave: never a servo on an unchecked
// stretch, never one frame's handling longer than its bound, docs/protocol.md section 5).
//
//   PathCheck c;
//   if (!c.begin(q0, q1, why, cap)) refuse;          // both ends (2 evaluations)
//   int8_t r = c.run(8, why, cap);                    // -1 refused, 0 more to do, 1 all clear
//   motion.set_limit(c.proven());                     // the fraction proven from the start
class PathCheck {
 public:
  bool begin(const float q0[kJoints], const float q1[kJoints], char *why, size_t cap);
  // The same for a target in whole tenths (a frame's): the target's own check first, so its
  // reason is the one pose_ok gives; no float copy of it on the stack.
  bool begin(const float q0[kJoints], const int32_t t1[kJoints], char *why, size_t cap);
  int8_t run(uint16_t evals, char *why, size_t cap);
  float proven() const;
  bool active() const { return active_; }
  void cancel() { active_ = false; }

 private:
  bool start(const float q0[kJoints], char *why, size_t cap);  // q1_ is set
  float q0_[kJoints], q1_[kJoints];
  uint32_t n_ = 1, k_ = 1, until_ = 0;
  bool active_ = false;
};

}  // namespace jm
