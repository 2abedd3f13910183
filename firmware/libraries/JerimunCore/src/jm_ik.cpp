// jm_ik.cpp: see jm_ik.h.
#include "jm_ik.h"

#include <math.h>

#include "jm_config.h"

namespace jm {

bool ik_elbow_up(float x, float y, float z, float theta5, float q[5]) {
  const float kRad = 57.29577951308232f;
  float a1 = JM_CFG(cfg::kLinkMm, 0), a2 = JM_CFG(cfg::kLinkMm, 1);
  float a3 = JM_CFG(cfg::kLinkMm, 2), a4 = JM_CFG(cfg::kLinkMm, 3);
  float w = sqrtf(x * x + y * y) - a4;  // top view: the wrist's reach
  float h = z - a1;                     // side view: the wrist's height above the shoulder
  float k = sqrtf(w * w + h * h);
  if (k > a2 + a3 || k < fabsf(a2 - a3) || k <= 0.0f) return false;
  float alpha = atan2f(h, w);
  float cg = (a2 * a2 + k * k - a3 * a3) / (2.0f * a2 * k);
  float cb = (a2 * a2 + a3 * a3 - k * k) / (2.0f * a2 * a3);
  cg = cg > 1.0f ? 1.0f : (cg < -1.0f ? -1.0f : cg);  // rounding at full stretch only
  cb = cb > 1.0f ? 1.0f : (cb < -1.0f ? -1.0f : cb);
  float gamma = acosf(cg), beta = acosf(cb);
  q[0] = atan2f(y, x) * kRad;
  q[1] = 90.0f - (alpha + gamma) * kRad;
  q[2] = 90.0f - beta * kRad;
  q[3] = -q[1] - q[2];
  q[4] = theta5;
  for (int i = 0; i < 4; i++) {  // into (-180, 180], as jerimun.kinematics.wrap180
    while (q[i] > 180.0f) q[i] -= 360.0f;
    while (q[i] <= -180.0f) q[i] += 360.0f;
  }
  return true;
}

}  // namespace jm
