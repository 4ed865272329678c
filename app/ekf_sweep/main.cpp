// ekf_sweep — sweep the disturbance EKF's response knob (disturbance_time_constant_s, see
// core/estimation/ekf_params.hpp) in the closed-loop hover harness
// (sim_hal/hover/hover_sim.hpp) and print, per knob value, the steady-state estimate noise
// and the convergence time after a disturbance step. tools/ekf_sweep runs it and plots the
// trade-off.
//
// Scenario (issue 4's case): model m = 4.5 kg, J = diag(0.10, 0.10, 0.18) (config/omav.yaml),
// true mass 5 % higher, Δf_W = [1.0, −0.5, −2.0] N, Δτ_B = [0, 0, 0.5] N·m, sensor noise as
// sim.noise at 200 Hz, other EKF parameters as config/omav.yaml's defaults.
//   noise: RMS over seeds and [3, 6) s of |estimate − true effective disturbance| (N, N·m).
//   step at 6 s, two sizes: small Δf_W += [0.5, 0, 0] N, Δτ_B += [0, 0, 0.05] N·m (inside what
//   the gate tolerates) and large [2, 0, 0] N, [0, 0, 0.3] N·m (trips the gate lock-out
//   recovery). Convergence time: from the step to the last time the SEED-AVERAGED error along
//   the step axis exceeds 10 % of the step (the response of the mean, separate from the
//   noise); NaN if not settled 0.5 s before the 4 s window ends.
//
// Usage: ekf_sweep [seeds [accel_noise_m_s2_rt_s [ang_accel_noise_rad_s2_rt_s]]]   (CSV on stdout)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "sim_hal/hover/hover_sim.hpp"

using namespace omav;

namespace {

constexpr double kStep_s = 6.0;
constexpr double kWindow_s = 4.0;

struct StepResult {
  double force_conv_s, torque_conv_s, recoveries;
};
struct Row {
  double force_noise_N{0}, torque_noise_Nm{0};
  StepResult small{}, large{};
};

ekfsim::HoverSimConfig scenario(const DisturbanceEkfParams& ekf, std::uint64_t seed) {
  ekfsim::HoverSimConfig c;
  c.model.mass_kg = 4.5;
  c.model.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  c.mass_factor = 1.05;
  c.d_true.df_W_N = Vec3(1.0, -0.5, -2.0);
  c.d_true.dtau_B_Nm = Vec3(0.0, 0.0, 0.5);
  c.ekf = ekf;
  c.seed = seed;
  return c;
}

double settle_time(const std::vector<double>& mean_err, double dt, double band) {
  double last = 0.0;
  for (std::size_t i = 0; i < mean_err.size(); ++i)
    if (std::fabs(mean_err[i]) > band) last = static_cast<double>(i + 1) * dt;
  return last > kWindow_s - 0.5 ? std::nan("") : last;
}

// Runs all seeds with one step size; accumulates the pre-step noise into sf/st/n.
StepResult run_step(const DisturbanceEkfParams& ekf, int seeds, double df, double dtau,
                    double& sf, double& st, double& n) {
  const double dt = 0.005;
  const std::size_t len = static_cast<std::size_t>(kWindow_s / dt + 0.5);
  std::vector<double> ef(len, 0.0), et(len, 0.0);
  double recoveries = 0.0;
  for (int k = 1; k <= seeds; ++k) {
    const ekfsim::HoverSimConfig c = scenario(ekf, static_cast<std::uint64_t>(k));
    ekfsim::HoverSim s(c);
    while (s.t_s() < kStep_s - 1e-9) {
      s.step();
      if (s.t_s() >= 3.0) {
        const Disturbance e = s.effective_disturbance();
        sf += (s.ekf().disturbance().df_W_N - e.df_W_N).squaredNorm();
        st += (s.ekf().disturbance().dtau_B_Nm - e.dtau_B_Nm).squaredNorm();
        n += 1.0;
      }
    }
    const std::uint64_t rec0 = s.ekf().counters().gate_recoveries;
    Disturbance d = c.d_true;
    d.df_W_N.x() += df;
    d.dtau_B_Nm.z() += dtau;
    s.set_true_disturbance(d);
    for (std::size_t i = 0; i < len; ++i) {
      s.step();
      const Disturbance e = s.effective_disturbance();
      ef[i] += (s.ekf().disturbance().df_W_N.x() - e.df_W_N.x()) / seeds;
      et[i] += (s.ekf().disturbance().dtau_B_Nm.z() - e.dtau_B_Nm.z()) / seeds;
    }
    recoveries += static_cast<double>(s.ekf().counters().gate_recoveries - rec0) / seeds;
  }
  return {settle_time(ef, dt, 0.1 * df), settle_time(et, dt, 0.1 * dtau), recoveries};
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
  DisturbanceEkfParams base;  // defaults = config/omav.yaml's ekf section
  if (argc > 2) base.accel_noise_m_s2_rt_s = std::atof(argv[2]);
  if (argc > 3) base.ang_accel_noise_rad_s2_rt_s = std::atof(argv[3]);
  const std::vector<double> taus = {0.05, 0.07, 0.1, 0.14, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0, 1.4};
  std::printf("tau_s,force_noise_rms_N,torque_noise_rms_Nm,small_force_conv_s,small_torque_conv_s,"
              "small_recoveries,large_force_conv_s,large_torque_conv_s,large_recoveries\n");
  for (double tau : taus) {
    DisturbanceEkfParams p = base;
    p.disturbance_time_constant_s = tau;
    double sf = 0.0, st = 0.0;
    double n = 0.0;
    const StepResult small = run_step(p, seeds, 0.5, 0.05, sf, st, n);
    const StepResult large = run_step(p, seeds, 2.0, 0.3, sf, st, n);
    std::printf("%.3f,%.5f,%.6f,%.3f,%.3f,%.2f,%.3f,%.3f,%.2f\n", tau, std::sqrt(sf / n),
                std::sqrt(st / n), small.force_conv_s, small.torque_conv_s, small.recoveries,
                large.force_conv_s, large.torque_conv_s, large.recoveries);
    std::fflush(stdout);
  }
  return 0;
}
