// check_poses: the firmware's validator on poses from stdin, for the comparison with the
// Python validator (tests/test_firmware_host.py).
//   stdin:  "P q1 q2 q3 q4 q5"            one pose, degrees   -> "1" or "0 <reason>"
//           "M a1..a5 b1..b5"             a straight motion   -> "1" or "0 <reason>"
//           "E a1..a5 b1..b5"             the same motion     -> "<1|0> <pose evaluations>"
//           "K x y z"                     the master's IK     -> "q1 .. q5" degrees or "-"
// Angles are converted to tenths of a degree as on the wire (the slave only ever sees tenths).
#include <cstdio>
#include <cstring>

#include "jm_ik.h"
#include "jm_validate.h"

int main() {
  char kind[4];
  while (std::scanf("%3s", kind) == 1) {
    double a[10];
    if (kind[0] == 'K') {
      if (std::scanf("%lf %lf %lf", &a[0], &a[1], &a[2]) != 3) return 2;
      float q[5];
      if (jm::ik_elbow_up((float)a[0], (float)a[1], (float)a[2], 0.0f, q))
        std::printf("%.4f %.4f %.4f %.4f %.4f\n", q[0], q[1], q[2], q[3], q[4]);
      else
        std::puts("-");
      continue;
    }
    int n = kind[0] == 'M' || kind[0] == 'E' ? 10 : 5;
    for (int i = 0; i < n; i++)
      if (std::scanf("%lf", &a[i]) != 1) return 2;
    float q0[5], q1[5];
    for (int i = 0; i < 5; i++) q0[i] = (float)(a[i] * 10.0);
    for (int i = 0; i < 5; i++) q1[i] = n == 10 ? (float)(a[5 + i] * 10.0) : q0[i];
    char why[24] = "";
    if (kind[0] == 'E') {  // what the arm's path check costs: pose evaluations, ends included
      jm::PathCheck c;
      long evals = 2;
      int8_t r = c.begin(q0, q1, why, sizeof why) ? 0 : -1;
      while (r == 0) {
        r = c.run(1, why, sizeof why);
        evals++;
      }
      if (c.begin(q0, q1, why, sizeof why) && !c.active()) evals = 2;  // nothing between
      std::printf("%d %ld\n", r > 0 ? 1 : 0, evals);
      continue;
    }
    bool ok = n == 10 ? jm::path_ok(q0, q1, why, sizeof why) : jm::pose_ok(q0, why, sizeof why);
    if (std::strlen(why) >= sizeof why) return 3;
    if (ok) std::puts("1");
    else std::printf("0 %s\n", why);
  }
  return 0;
}
