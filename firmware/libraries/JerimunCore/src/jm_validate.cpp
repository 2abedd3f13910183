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

// gap between the intervals [a0, a1] and [b0, b1] (ends in any order); <= 0 when they overlap
float box_gap(float a0, float a1, float b0, float b1) {
  float alo = a0 < a1 ? a0 : a1, ahi = a0 < a1 ? a1 : a0;
  float blo = b0 < b1 ? b0 : b1, bhi = b0 < b1 ? b1 : b0;
  float g1 = blo - ahi, g2 = alo - bhi;
  return g1 > g2 ? g1 : g2;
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
  z[1] = JM_CFG(cfg::kLinkMm, 0);
  for (uint8_t i = 0; i < 3; i++) {
    float t = phi[i] * kDegToRad;
    r[i + 2] = r[i + 1] + JM_CFG(cfg::kLinkMm, i + 1) * sinf(t);
    z[i + 2] = z[i + 1] + JM_CFG(cfg::kLinkMm, i + 1) * cosf(t);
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

// The margins of one pose, each >= 0 when its rule holds (safety.py margins(), payload 0):
// servo limits (deg), bench and self-collision (mm), holding torque (kgf.cm). Returns true
// when all hold; otherwise writes the first broken rule into why. *bench_mm, *pair_mm and
// *torque get the smallest margin of each kind, for the path check's safe skipping.
static bool margins_ok(const float q[kJoints], char *why, size_t cap, float *bench_mm,
                       float *pair_mm, float *torque, bool limits = true) {
  for (uint8_t j = 0; limits && j < kJoints; j++) {
    float s = JM_CFG(cfg::kZeroDeg, j) + JM_CFG(cfg::kDirection, j) * (q[j] * 0.1f);
    float lo = s - JM_CFG(cfg::kServoMinDeg, j), hi = JM_CFG(cfg::kServoMaxDeg, j) - s;
    if (!((lo < hi ? lo : hi) >= 0.0f)) {
      char jn[3] = {'j', (char)('1' + j), 0};
      say(why, cap, jn, " servo limit", "", 0, false);
      return false;
    }
  }
  float r[5], z[5];
  plane_points(q, r, z);
  float mb = 1e9f, mp = 1e9f, mt = 1e9f;
  bool ok = true;
  for (uint8_t i = 0; i < cfg::kCapsules; i++) {
    if (JM_CFG(cfg::kCapFixed, i)) continue;
    uint8_t a = JM_CFG(cfg::kCapA, i), b = JM_CFG(cfg::kCapB, i);
    float low = z[a] < z[b] ? z[a] : z[b];
    float m = low - (cfg::kBenchZMm + JM_CFG(cfg::kCapRadiusMm, i) + cfg::kClearanceMm);
    if (m < mb) mb = m;
    if (ok && m < 0.0f) {
      uint8_t p = z[a] <= z[b] ? a : b;
      static const char *const kPoint[5] = {"base", "shoulder", "elbow", "wrist", "tool"};
      say(why, cap, "bench ", kPoint[p], " z=", round_mm(z[p] - cfg::kBenchZMm), true);
      ok = false;
    }
  }
  for (uint8_t k = 0; k < cfg::kPairs; k++) {
    uint8_t i = JM_CFG(cfg::kPairI, k), j = JM_CFG(cfg::kPairJ, k);
    uint8_t ia = JM_CFG(cfg::kCapA, i), ib = JM_CFG(cfg::kCapB, i), ja = JM_CFG(cfg::kCapA, j), jb = JM_CFG(cfg::kCapB, j);
    float need = JM_CFG(cfg::kCapRadiusMm, i) + JM_CFG(cfg::kCapRadiusMm, j) + cfg::kClearanceMm;
    // the gap between the two segments' bounding boxes is a lower bound of their distance:
    // when it alone clears them, that bound is the margin (smaller or equal: safe for the
    // path's skipping), and the exact distance is not needed
    float gr = box_gap(r[ia], r[ib], r[ja], r[jb]), gz = box_gap(z[ia], z[ib], z[ja], z[jb]);
    float lb = gr > gz ? gr : gz;
    float d = lb > need ? lb : segment_distance(r[ia], z[ia], r[ib], z[ib], r[ja], z[ja], r[jb], z[jb]);
    float m = d - need;
    if (m < mp) mp = m;
    if (ok && m < 0.0f) {
      say(why, cap, cfg::kCapName[j], " hits ", cfg::kCapName[i], 0, false);
      ok = false;
    }
  }
  // holding torque: tau_j = sum over the masses beyond joint j of kg * (x_mass - r_j), in
  // kg.mm / 10 = kgf.cm; each mass's reach is worked out once
  float xm[cfg::kMasses], km[cfg::kMasses];
  uint8_t am[cfg::kMasses];
  for (uint8_t k = 0; k < cfg::kMasses; k++) {
    uint8_t a = JM_CFG(cfg::kMassA, k), b = JM_CFG(cfg::kMassB, k);
    xm[k] = r[a] + JM_CFG(cfg::kMassAt, k) * (r[b] - r[a]);
    km[k] = JM_CFG(cfg::kMassFixed, k) ? 0.0f : JM_CFG(cfg::kMassKg, k);
    am[k] = a;
  }
  for (uint8_t t = 0; t < 3; t++) {
    uint8_t jt = JM_CFG(cfg::kTorqueJoint, t);
    float rj = r[jt];
    float tau = 0.0f;  // payload 0: the arm does not know what it carries
    for (uint8_t k = 0; k < cfg::kMasses; k++)
      if (am[k] >= jt) tau = tau + km[k] * (xm[k] - rj);
    tau = tau / 10.0f;  // kg.mm -> kgf.cm
    float m = cfg::kServoTorqueKgfCm - fabsf(tau);
    if (m < mt) mt = m;
    if (ok && m < 0.0f) {
      static const char *const kJoint[3] = {"shoulder", "elbow", "wrist"};
      say(why, cap, kJoint[t], " torque", "", 0, false);
      ok = false;
    }
  }
  if (bench_mm) *bench_mm = mb;
  if (pair_mm) *pair_mm = mp;
  if (torque) *torque = mt;
  return ok;
}

bool pose_ok(const float q[kJoints], char *why, size_t cap) {
  return margins_ok(q, why, cap, nullptr, nullptr, nullptr);
}

uint32_t path_samples(const float q0[kJoints], const float q1[kJoints]) {
  // safety.path_samples: no point of the arm moves more than path_step_mm between two samples
  float travel = 0.0f;
  for (uint8_t t = 0; t < 3; t++) {
    uint8_t j = JM_CFG(cfg::kTorqueJoint, t);
    travel += fabsf(q1[j] - q0[j]) * 0.1f * (3.14159265358979f / 180.0f) * JM_CFG(cfg::kLeverMm, t);
  }
  float n = ceilf(travel / cfg::kPathStepMm - 1e-6f);
  return n < 1.0f ? 1u : (uint32_t)n;
}

namespace {
// How many samples after one with these margins are certainly clear (see path_ok).
uint32_t clear_ahead(float mb, float mp, float mt, float step, float torque_rate) {
  float skip = mb / step;
  if (mp / (2.0f * step) < skip) skip = mp / (2.0f * step);
  if (torque_rate > 0.0f && mt / torque_rate < skip) skip = mt / torque_rate;
  return skip > 2.0f ? (uint32_t)(skip - 1.0f) : 0u;  // one sample of slack
}
}  // namespace

namespace {
float torque_rate() {
  float mass = 0.0f;
  for (uint8_t k = 0; k < cfg::kMasses; k++) mass += JM_CFG(cfg::kMassKg, k);
  return 2.0f * cfg::kPathStepMm * mass / 10.0f;
}
}  // namespace

// safety.check_path: both ends, then the n - 1 poses between, evenly spaced on the line.
// Between two samples no point moves more than one step, so a bench margin falls by at most
// one step a sample, a pair's by two, a torque by 2 * step * (total mass) / 10: a pose whose
// margins are large proves the samples next to it clear, and they are not computed (never
// one that could fail, so the verdict is the one of checking every sample). Both ends prove
// their neighbours; servo limits are linear in q, so both ends within them means every pose
// between is. On the 328P one pose evaluation costs about 4 ms of soft float.
bool PathCheck::begin(const float q0[kJoints], const float q1[kJoints], char *why,
                      size_t cap) {
  for (uint8_t j = 0; j < kJoints; j++) q1_[j] = q1[j];
  return start(q0, why, cap);
}

bool PathCheck::begin(const float q0[kJoints], const int32_t t1[kJoints], char *why,
                      size_t cap) {
  for (uint8_t j = 0; j < kJoints; j++) q1_[j] = (float)t1[j];
  return start(q0, why, cap);
}

bool PathCheck::start(const float q0[kJoints], char *why, size_t cap) {
  // the end first (a refused target is named by its own reason, as pose_ok gives it), then
  // the start; each end proves the samples next to it
  active_ = false;
  float step = cfg::kPathStepMm, tr = torque_rate();
  float mb, mp, mt;
  if (!margins_ok(q1_, why, cap, &mb, &mp, &mt)) return false;
  uint32_t back = clear_ahead(mb, mp, mt, step, tr);
  if (!margins_ok(q0, why, cap, &mb, &mp, &mt)) return false;
  uint32_t from = 1 + clear_ahead(mb, mp, mt, step, tr);
  n_ = path_samples(q0, q1_);
  until_ = n_ > back ? n_ - back : 0;  // samples >= until are proven by q1
  k_ = from;
  for (uint8_t j = 0; j < kJoints; j++) q0_[j] = q0[j];
  active_ = k_ < until_;
  return true;
}

int8_t PathCheck::run(uint16_t evals, char *why, size_t cap) {
  float step = cfg::kPathStepMm, tr = torque_rate();
  float q[kJoints], mb, mp, mt;
  while (active_ && evals > 0) {
    evals--;
    float u = (float)k_ / (float)n_;
    for (uint8_t j = 0; j < kJoints; j++) q[j] = q0_[j] + u * (q1_[j] - q0_[j]);
    if (!margins_ok(q, why, cap, &mb, &mp, &mt, false)) {  // limits: by the ends
      active_ = false;
      return -1;
    }
    k_ += 1 + clear_ahead(mb, mp, mt, step, tr);
    if (k_ >= until_) active_ = false;
  }
  return active_ ? 0 : 1;
}

float PathCheck::proven() const {
  // samples below k_ are clear: the line is proven up to sample k_ - 1, all of it once done
  return active_ ? (float)(k_ - 1) / (float)n_ : 1.0f;
}

bool path_ok(const float q0[kJoints], const float q1[kJoints], char *why, size_t cap) {
  PathCheck c;
  if (!c.begin(q0, q1, why, cap)) return false;
  int8_t r;
  while ((r = c.run(0xFFFF, why, cap)) == 0) {
  }
  return r > 0;
}

}  // namespace jm
