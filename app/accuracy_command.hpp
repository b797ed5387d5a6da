#pragma once
/// \file
/// `avalanche accuracy`: what accuracy costs in time. A reference scene is packed and pre-sheared
/// once; every rung of a ladder of settings (time step, shear rate, skin, effects) then shears a
/// copy of that state over the same strain window, and its observables are compared with the
/// finest rung of its ladder, beside its cost in particle-steps per second.
#include <string>
#include <vector>

namespace av::app {

struct AccuracyOptions {
  std::string scene_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  double window = 0.01;     ///< strain sheared per rung (the first quarter is discarded)
  double prep_strain = 0.5; ///< pre-shear of the common start state
  double prep_rate = 1e-4;  ///< strain per step of the pre-shear
  std::vector<std::string> ladders = {"dt", "rate", "skin", "effects"};
  double s_lo = 1e-6, s_hi = 1e-1; ///< window of the MLE fit of P(S)
  int threads = 1;
  bool plot = true;
};

/// One rung's outcome.
struct AccuracyRow {
  std::string ladder, setting;
  bool reference = false;
  double steps = 0, seconds = 0, particle_steps_per_second = 0;
  double sigma = 0, sigma_se = 0, pressure = 0, pressure_se = 0;
  double coordination = 0, sliding_fraction = 0;
  double events = 0, tau = 0, tau_lo = 0, tau_hi = 0, ks_vs_reference = 0;
  double err_sigma = 0, err_pressure = 0, err_coordination = 0, err_sliding = 0, err_tau = 0;
};

/// Runs the ladders, writes DIR/accuracy.csv, DIR/accuracy.md and (with plot) DIR/accuracy.png.
std::vector<AccuracyRow> run_accuracy(const AccuracyOptions& opt);

} // namespace av::app
