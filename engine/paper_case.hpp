#pragma once
/// @file paper_case.hpp
/// One run of the paper's §2.6 case study, wired end to end: the kinematic weave north of
/// Seoul (100 s), the radar's tactical MEMS IMU in the nose through the inverse INS and the
/// IMU error model, the statistical EGI of Table 1, and the radar's integrated navigation
/// through the lever arm and mounting. The campaign engine generalizes this wiring; until
/// then it is `navmc demo`'s second half and the paper-case test's subject.

#include <array>
#include <cstdint>

#include "nav/error_state.hpp"

namespace navmc::engine {

struct PaperCaseOptions {
  std::uint64_t seed = 20210223;  ///< campaign seed (run 0)
  double egi_rate_hz = 50.0;      ///< [Hz] statistical EGI output rate (the paper gives none)
};

struct PaperCaseResult {
  int epochs = 0;                                   ///< EGI updates recorded
  std::array<double, nav::kNumStates> inside_3sigma{};  ///< [-] fraction of epochs with |e_i| ≤ 3σ_i
  double rms_radar_pos_m = 0.0;                     ///< [m] 3-D position error RMS of the radar filter
  double rms_egi_pos_m = 0.0;                       ///< [m] 3-D position error RMS of the EGI output
  nav::StateVec final_error = nav::StateVec::Zero();  ///< error-state at the end
  nav::StateVec final_sigma = nav::StateVec::Zero();  ///< its 1σ from the filter's P
};

PaperCaseResult run_paper_case(const PaperCaseOptions& options = {});

}  // namespace navmc::engine
