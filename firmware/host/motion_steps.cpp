// motion_steps: the largest step the setpoint makes in one update of an eased move, with the
// main loop stalled once (issue 26: an eased move had no cap on its time step, so a loop held
// up for 400 ms moved the servos 400 ms of the profile at once).
//
//   motion_steps STALL_MS     prints "normal <tenths> stall <tenths>": the largest step of the
//                             moves's updates 20 ms apart, and of the one after a STALL_MS gap
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "jm_motion.h"

int main(int argc, char **argv) {
  uint32_t stall = argc > 1 ? (uint32_t)std::atoi(argv[1]) : 400;
  const int16_t home[5] = {0, 0, 0, 0, 0}, target[5] = {600, 0, 0, 0, 0};
  jm::Motion m;
  m.reset(home);
  m.start_ease(target, 1000, 0);  // 60 deg in 1 s: peak 90 deg/s
  float normal = 0, after = 0, last = m.q(0);
  uint32_t t = 0;
  bool stalled = false;
  while (m.mode() != jm::Motion::HOLD && t < 10000) {
    bool gap = !stalled && t >= 300;
    t += gap ? stall : 20;
    stalled = stalled || gap;
    m.update(t);
    float step = std::fabs(m.q(0) - last);
    last = m.q(0);
    if (gap) after = step;
    else if (step > normal) normal = step;
  }
  std::printf("normal %.1f stall %.1f end %.1f\n", normal, after, m.q(0));
  return 0;
}
