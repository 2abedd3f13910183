// jm_ik: the paper's inverse kinematics (section 2.1.2) for the master bench: elbow up, the
// base facing the point, a4 kept parallel to the bench. atan2 instead of the paper's atan
// (quadrants, x = 0), and an out-of-reach point is refused instead of taking acos of |v| > 1.
// The same equations as jerimun.kinematics.ik(p, elbow="up", reach="front").
//
//   float q[5];
//   if (jm::ik_elbow_up(280, 0, 208, 0, q)) ...    // q = {0, 0, 0, 0, 0} degrees
#pragma once

namespace jm {

// x, y, z in mm; theta5 (the gripper) is passed through; q out in DEGREES.
// Returns false when the point is out of reach (q untouched).
bool ik_elbow_up(float x, float y, float z, float theta5, float q[5]);

}  // namespace jm
