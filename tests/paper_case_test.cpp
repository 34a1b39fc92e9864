// The paper's §2.6 case study (engine/paper_case.hpp): the radar's integrated navigation on
// a tactical IMU in the nose, aided by a statistical EGI (Table 1) through the lever arm,
// over the 100 s weave.

#include <gtest/gtest.h>

#include <cstdio>

#include "engine/paper_case.hpp"

namespace navmc {
namespace {

TEST(PaperCase, RadarNavigationWithinThreeSigmaAndBetterThanTheEgi) {
  // GIVEN the paper's case with its fixed seed and the EGI at 50 Hz
  // WHEN the radar filter flies it
  const engine::PaperCaseResult r = engine::run_paper_case();
  // THEN every state's error is inside ±3σ at ≥ 99 % of the EGI epochs
  const char* names[7] = {"pos", "vel", "att", "b_a", "b_g", "s_a", "s_g"};
  for (int i = 0; i < nav::kNumStates; ++i) {
    if (i % 3 == 0) std::printf("  %-3s inside ±3σ:", names[i / 3]);
    std::printf(" %.1f %%", 100.0 * r.inside_3sigma[i]);
    if (i % 3 == 2) std::printf("\n");
    EXPECT_GE(r.inside_3sigma[i], 0.99) << "state " << i;
  }
  // AND the radar filter's position RMS is below the EGI's (the paper: 0.685 m vs 2.171 m)
  std::printf("paper case: radar filter position RMS %.3f m, EGI output position RMS %.3f m (%d epochs)\n",
              r.rms_radar_pos_m, r.rms_egi_pos_m, r.epochs);
  EXPECT_LT(r.rms_radar_pos_m, r.rms_egi_pos_m);
  EXPECT_EQ(r.epochs, 5000);
}

TEST(PaperCase, SameSeedIsBitIdentical) {
  const engine::PaperCaseResult a = engine::run_paper_case(), b = engine::run_paper_case();
  EXPECT_EQ(a.final_error, b.final_error);
  engine::PaperCaseOptions o;
  o.seed = 1;
  EXPECT_NE(engine::run_paper_case(o).final_error, a.final_error);
}

}  // namespace
}  // namespace navmc
