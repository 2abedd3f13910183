// jm_validate.cpp: see jm_validate.h.
#include "jm_validate.h"

#include <math.h>

#include "jm_config.h"

namespace jm {

namespace {
const float kDegToRad = 0.017453292519943295f;

float clip01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
float ratio(float num, float den, float floor_) { return den > floor_ ? num / den : 0.0f; }

void say(char *why, size_t cap, const char *a, const char *b, const char *c, int32_t num,
         bool with_num) {
  size_t at = put_str(why, 0, cap, a);
  at = put_str(why, at, cap, b);
  at = put_str(why, at, cap, c);
  if (with_num) put_int(why, at, cap, num);
}

int32_t round_mm(float x) { return (int32_t)(x >= 0 ? floorf(x + 0.5f) : -floorf(-x + 0.5f)); }
}  // namespace

void plane_points(const float q[kJoints], float r[5], float z[5]) {
  // phi: the absolute angle of a2, a3, a4 from the vertical (kinematics.py, _fk_one)
  float p2 = q[1] * 0.1f;
  float p3 = p2 + 90.0f + q[2] * 0.1f;
  float p4 = p3 + q[3] * 0.1f;
  const float phi[3] = {p2, p3, p4};
  r[0] = 0.0f;
  z[0] = 0.0f;
  r[1] = 0.0f;
  z[1] = cfg::kLinkMm[0];
  for (uint8_t i = 0; i < 3; i++) {
    float t = phi[i] * kDegToRad;
    r[i + 2] = r[i + 1] + cfg::kLinkMm[i + 1] * sinf(t);
    z[i + 2] = z[i + 1] + cfg::kLinkMm[i + 1] * cosf(t);
  }
}

float segment_distance(float ax, float az, float bx, float bz, float cx, float cz, float dx,
                       float dz) {
  float ux = bx - ax, uz = bz - az;
  float vx = dx - cx, vz = dz - cz;
  float wx = ax - cx, wz = az - cz;
  float a = ux * ux + uz * uz;
  float b = ux * vx + uz * vz;
  float e = vx * vx + vz * vz;
  float c = ux * wx + uz * wz;
  float f = vx * wx + vz * wz;
  float tiny = 1e-12f * (a * e) + 1e-30f;
  float s = clip01(ratio(b * f - c * e, a * e - b * b, tiny));
  float t = clip01(ratio(b * s + f, e, 1e-30f));
  s = clip01(ratio(b * t - c, a, 1e-30f));
  float px = wx + s * ux - t * vx, pz = wz + s * uz - t * vz;
  return sqrtf(px * px + pz * pz);
}

bool pose_ok(const float q[kJoints], char *why, size_t cap) {
  for (uint8_t j = 0; j < kJoints; j++) {
    float deg = q[j] * 0.1f;
    if (!(deg >= cfg::kMinDeg[j] && deg <= cfg::kMaxDeg[j])) {
      char jn[3] = {'j', (char)('1' + j), 0};
      say(why, cap, jn, " limit", "", 0, false);
      return false;
    }
  }
  float r[5], z[5];
  plane_points(q, r, z);
  for (uint8_t i = 0; i < cfg::kCapsules; i++) {
    if (cfg::kCapFixed[i]) continue;
    uint8_t a = cfg::kCapA[i], b = cfg::kCapB[i];
    float low = z[a] < z[b] ? z[a] : z[b];
    if (low - (cfg::kBenchZMm + cfg::kCapRadiusMm[i] + cfg::kClearanceMm) < 0.0f) {
      say(why, cap, "bench ", cfg::kCapName[i], " z=", round_mm(low), true);
      return false;
    }
  }
  for (uint8_t k = 0; k < cfg::kPairs; k++) {
    uint8_t i = cfg::kPairI[k], j = cfg::kPairJ[k];
    uint8_t ia = cfg::kCapA[i], ib = cfg::kCapB[i], ja = cfg::kCapA[j], jb = cfg::kCapB[j];
    float d = segment_distance(r[ia], z[ia], r[ib], z[ib], r[ja], z[ja], r[jb], z[jb]);
    if (d - (cfg::kCapRadiusMm[i] + cfg::kCapRadiusMm[j] + cfg::kClearanceMm) < 0.0f) {
      say(why, cap, cfg::kCapName[i], " hits ", cfg::kCapName[j], 0, false);
      return false;
    }
  }
  return true;
}

bool path_ok(const float q0[kJoints], const float q1[kJoints], char *why, size_t cap) {
  // TODO(safety): mirror check_path's sampling rule exactly once jerimun/safety.py lands.
  float reach = cfg::kLinkMm[1] + cfg::kLinkMm[2] + cfg::kLinkMm[3];
  float dmax = 0;
  for (uint8_t j = 1; j < 4; j++) {
    float d = fabsf(q1[j] - q0[j]) * 0.1f * kDegToRad;
    if (d > dmax) dmax = d;
  }
  uint16_t n = (uint16_t)ceilf(3.0f * dmax * reach / cfg::kPathStepMm);
  if (n < 1) n = 1;
  float q[kJoints];
  for (uint16_t k = 1; k <= n; k++) {
    float u = (float)k / (float)n;
    for (uint8_t j = 0; j < kJoints; j++) q[j] = q0[j] + (q1[j] - q0[j]) * u;
    if (!pose_ok(q, why, cap)) return false;
  }
  return true;
}

}  // namespace jm
