// ekf_sweep — sweep the disturbance EKF's response knob (disturbance_time_constant_s, see
// core/estimation/ekf_params.hpp) in the closed-loop hover harness and print, per knob value
// and seed, the steady-state estimate noise and the convergence time after a disturbance step.
//
// Scenario (issue 4's case): model m = 4.5 kg, J = diag(0.10, 0.10, 0.18) (config/omav.yaml),
// true mass 5 % higher, Δf_W = [1.0, −0.5, −2.0] N, Δτ_B = [0, 0, 0.5] N·m, sensor noise as
// sim.noise at 200 Hz. Noise: RMS of (estimate − true effective disturbance) over [3, 6) s.
// Step at 6 s: Δf_W += [2, 0, 0] N and Δτ_B += [0, 0, 0.3] N·m. Convergence time: from the step
// to the last time the error exceeds 10 % of the step (window 6 s); NaN if it never settles.
//
// Usage: ekf_sweep [seeds_per_value [accel_noise_m_s2_rt_s [ang_accel_noise_rad_s2_rt_s]]]
// (CSV on stdout; other parameters are DisturbanceEkfParams' defaults = config/omav.yaml)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "app/ekf_sweep/hover_sim.hpp"

using namespace omav;

namespace {

struct Row {
  double force_noise_N{0}, torque_noise_Nm{0}, force_conv_s{0}, torque_conv_s{0};
};

Row run(double tau_s, std::uint64_t seed, const DisturbanceEkfParams& base) {
  ekfsim::HoverSimConfig c;
  c.model.mass_kg = 4.5;
  c.model.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  c.mass_factor = 1.05;
  c.d_true.df_W_N = Vec3(1.0, -0.5, -2.0);
  c.d_true.dtau_B_Nm = Vec3(0.0, 0.0, 0.5);
  c.ekf = base;
  c.ekf.disturbance_time_constant_s = tau_s;
  c.seed = seed;
  ekfsim::HoverSim s(c);

  const double t_step = 6.0, window = 6.0;
  const Vec3 df_step(2.0, 0.0, 0.0), dt_step(0.0, 0.0, 0.3);
  double sf = 0.0, st = 0.0;
  int n = 0;
  double last_f = t_step, last_t = t_step;
  bool stepped = false;
  while (s.t_s() < t_step + window - 1e-9) {
    if (!stepped && s.t_s() >= t_step - 1e-9) {
      Disturbance d = c.d_true;
      d.df_W_N += df_step;
      d.dtau_B_Nm += dt_step;
      s.set_true_disturbance(d);
      stepped = true;
    }
    s.step();
    const Disturbance e = s.effective_disturbance();
    const double ef = (s.ekf().disturbance().df_W_N - e.df_W_N).norm();
    const double et = (s.ekf().disturbance().dtau_B_Nm - e.dtau_B_Nm).norm();
    if (!stepped && s.t_s() >= 3.0) {
      sf += ef * ef;
      st += et * et;
      ++n;
    }
    if (stepped) {
      if (ef > 0.1 * df_step.norm()) last_f = s.t_s();
      if (et > 0.1 * dt_step.norm()) last_t = s.t_s();
    }
  }
  Row r;
  r.force_noise_N = std::sqrt(sf / n);
  r.torque_noise_Nm = std::sqrt(st / n);
  const double end = t_step + window;
  r.force_conv_s = last_f > end - 1.0 ? std::nan("") : last_f - t_step;
  r.torque_conv_s = last_t > end - 1.0 ? std::nan("") : last_t - t_step;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  DisturbanceEkfParams base;  // defaults = config/omav.yaml's ekf section
  if (argc > 2) base.accel_noise_m_s2_rt_s = std::atof(argv[2]);
  if (argc > 3) base.ang_accel_noise_rad_s2_rt_s = std::atof(argv[3]);
  const std::vector<double> taus = {0.03, 0.05, 0.07, 0.1, 0.14, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0};
  std::printf("tau_s,seed,force_noise_rms_N,torque_noise_rms_Nm,force_conv_s,torque_conv_s\n");
  for (double tau : taus) {
    for (int k = 1; k <= seeds; ++k) {
      const Row r = run(tau, static_cast<std::uint64_t>(k), base);
      std::printf("%.3f,%d,%.6f,%.6f,%.4f,%.4f\n", tau, k, r.force_noise_N, r.torque_noise_Nm,
                  r.force_conv_s, r.torque_conv_s);
    }
  }
  return 0;
}
