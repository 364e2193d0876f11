#pragma once

#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>

/// The radio channel formulas of MODEL §4 as pure free functions: elevation, LoS probability,
/// free-space loss, the Al-Hourani mean air-to-ground loss, the jammer-to-GCS ground link,
/// the air-to-air link and the Shannon rate. Distances in metres, angles in degrees, losses
/// in dB, gains linear, rates in bit/s.
namespace cosearch::radio {

/// Speed of light used by the free-space loss (MODEL §4: c = 3e8 m/s).
inline constexpr double kSpeedOfLightMps = 3e8;

/// How the mean air-to-ground loss averages the LoS and NLoS cases (scenario key
/// `radio.loss_average`).
enum class LossAverage {
  kDb,      ///< g = P_LoS L_LoS + P_NLoS L_NLoS in dB, as the paper (default)
  kLinear,  ///< average the linear gains: g = -10 lg(P_LoS 10^(-L_LoS/10) + P_NLoS 10^(-L_NLoS/10))
};

/// Propagation environment (scenario key `radio.environment`): the paper's constants or one of
/// Al-Hourani's 2014 presets (a, b of the S-curve and the LoS / NLoS excess losses).
enum class Environment { kPaper, kSuburban, kUrban, kDenseUrban, kHighRise };

/// The constants of the air-to-ground model (paper Eq. 6-9): P_LoS = 1/(1 + a exp(-b(theta-a))),
/// L_LoS = FSPL + los_excess_db, L_NLoS = FSPL + nlos_excess_db.
struct AirToGroundParams {
  double a = 11.9;               ///< S-curve offset (MODEL §4: a = b_2)
  double b = 0.13;               ///< S-curve slope (MODEL §4: b = b_1)
  double los_excess_db = 0.0;    ///< eta_LoS (the paper: 0)
  double nlos_excess_db = 20.0;  ///< eta_NLoS = psi_NLoS (the paper: 20 dB)
};

/// Al-Hourani et al. 2014 presets (suburban 4.88/0.43, 0.1/21 dB; urban 9.61/0.16, 1/20 dB;
/// dense urban 12.08/0.11, 1.6/23 dB; high-rise 27.23/0.08, 2.3/34 dB). For kPaper returns
/// `paper` unchanged (the scenario's b1, b2, excess losses).
AirToGroundParams environment_params(Environment env, const AirToGroundParams& paper);

/// Elevation angle seen from the ground point, in degrees: (180/pi) asin(H/d), d = sqrt(r^2+H^2).
/// r = horizontal distance (m, >= 0), H = height difference (m, > 0).
double elevation_deg(double horizontal_m, double altitude_m);
/// LoS probability for an elevation in degrees (MODEL §4: 1/(1 + a exp(-b (theta - a)))).
double los_probability(double elevation_deg, const AirToGroundParams& p);
/// Free-space path loss in dB: 20 lg d + 20 lg f_c + 20 lg(4 pi / c) (= 20 lg d + 38.46 dB at
/// 2 GHz). d in metres (> 0), f_c in Hz.
double fspl_db(double distance_m, double carrier_hz);
/// Mean air-to-ground loss g in dB between a ground node and an aircraft at `altitude_m`,
/// `horizontal_m` apart (MODEL §4, paper Eq. 6-9), averaged per `avg`.
double air_to_ground_loss_db(double horizontal_m, double altitude_m, double carrier_hz,
                             const AirToGroundParams& p, LossAverage avg = LossAverage::kDb);
/// Large-scale loss of the jammer -> GCS ground link in dB: FSPL(d_JG) (MODEL §4, paper Eq. 10).
/// The Exp(1) small-scale fading multiplies the linear gain separately (see SlotEngine).
double ground_link_loss_db(double distance_m, double carrier_hz);
/// Air-to-air loss between two UAVs in dB: free space over the 3-D distance (rssi_model = uav).
double air_to_air_loss_db(double distance_3d_m, double carrier_hz);
/// Shannon rate in bit/s: B log2(1 + sinr) (paper Eq. 16). sinr linear (>= 0), B in Hz.
/// log1p keeps tiny SINRs (jammed channels, ~1e-7) exact. Inline: it runs per UAV and sub-slot.
inline double shannon_rate_bps(double sinr, double bandwidth_hz) {
  return bandwidth_hz * std::log1p(sinr) / std::numbers::ln2;
}
/// Noise power in watts over the bandwidth: sigma^2 (dBm/MHz) x B. -100 dBm/MHz over 1 MHz
/// gives 1e-13 W (-100 dBm).
double noise_power_w(double noise_psd_dbm_per_mhz, double bandwidth_hz);

/// Scenario spelling of the enums ("db"/"linear"; "paper", "suburban", "urban", "dense_urban",
/// "high_rise"). parse_* return nullopt for unknown text.
std::string_view to_string(LossAverage v);
std::string_view to_string(Environment v);
std::optional<LossAverage> parse_loss_average(std::string_view s);
std::optional<Environment> parse_environment(std::string_view s);

}  // namespace cosearch::radio
