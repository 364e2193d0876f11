#include "radio/channel_model.h"

#include <cmath>
#include <numbers>

#include "radio/units.h"

namespace cosearch::radio {

AirToGroundParams environment_params(Environment env, const AirToGroundParams& paper) {
  // Al-Hourani, Kandeepan, Lardner, "Optimal LAP altitude for maximum coverage", IEEE WCL 2014,
  // Table I (a, b) and the excess losses (eta_LoS, eta_NLoS) at 2 GHz.
  switch (env) {
    case Environment::kPaper:
      return paper;
    case Environment::kSuburban:
      return {.a = 4.88, .b = 0.43, .los_excess_db = 0.1, .nlos_excess_db = 21.0};
    case Environment::kUrban:
      return {.a = 9.61, .b = 0.16, .los_excess_db = 1.0, .nlos_excess_db = 20.0};
    case Environment::kDenseUrban:
      return {.a = 12.08, .b = 0.11, .los_excess_db = 1.6, .nlos_excess_db = 23.0};
    case Environment::kHighRise:
      return {.a = 27.23, .b = 0.08, .los_excess_db = 2.3, .nlos_excess_db = 34.0};
  }
  return paper;
}

double elevation_deg(double horizontal_m, double altitude_m) {
  // MODEL §4: theta = (180/pi) asin(H/d), d = sqrt(r^2 + H^2).
  const double d = std::hypot(horizontal_m, altitude_m);
  return (180.0 / std::numbers::pi) * std::asin(altitude_m / d);
}

double los_probability(double elevation_deg, const AirToGroundParams& p) {
  // MODEL §4 (the S-curve the paper uses unnumbered before Eq. 6): P_LoS = 1 / (1 + a exp(-b (theta - a))).
  return 1.0 / (1.0 + p.a * std::exp(-p.b * (elevation_deg - p.a)));
}

double fspl_db(double distance_m, double carrier_hz) {
  // MODEL §4 (paper Eq. 7): 20 lg d + 20 lg f_c + 20 lg(4 pi / c).
  return 20.0 * std::log10(distance_m) + 20.0 * std::log10(carrier_hz) +
         20.0 * std::log10(4.0 * std::numbers::pi / kSpeedOfLightMps);
}

double air_to_ground_loss_db(double horizontal_m, double altitude_m, double carrier_hz,
                             const AirToGroundParams& p, LossAverage avg) {
  // MODEL §4 (paper Eq. 7-8, averaged as Eq. 6): L_LoS = FSPL + eta_LoS, L_NLoS = FSPL + eta_NLoS, averaged with
  // P_LoS either in dB (the paper) or over linear gains.
  const double d = std::hypot(horizontal_m, altitude_m);
  const double p_los = los_probability(elevation_deg(horizontal_m, altitude_m), p);
  const double fspl = fspl_db(d, carrier_hz);
  const double l_los = fspl + p.los_excess_db;
  const double l_nlos = fspl + p.nlos_excess_db;
  if (avg == LossAverage::kDb) return p_los * l_los + (1.0 - p_los) * l_nlos;
  const double gain = p_los * loss_db_to_gain(l_los) + (1.0 - p_los) * loss_db_to_gain(l_nlos);
  return -linear_to_db(gain);
}

double ground_link_loss_db(double distance_m, double carrier_hz) {
  return fspl_db(distance_m, carrier_hz);
}

double air_to_air_loss_db(double distance_3d_m, double carrier_hz) {
  return fspl_db(distance_3d_m, carrier_hz);
}

double noise_power_w(double noise_psd_dbm_per_mhz, double bandwidth_hz) {
  return dbm_to_w(noise_psd_dbm_per_mhz) * (bandwidth_hz / 1e6);
}

std::string_view to_string(LossAverage v) { return v == LossAverage::kDb ? "db" : "linear"; }

std::string_view to_string(Environment v) {
  switch (v) {
    case Environment::kPaper:
      return "paper";
    case Environment::kSuburban:
      return "suburban";
    case Environment::kUrban:
      return "urban";
    case Environment::kDenseUrban:
      return "dense_urban";
    case Environment::kHighRise:
      return "high_rise";
  }
  return "paper";
}

std::optional<LossAverage> parse_loss_average(std::string_view s) {
  if (s == "db") return LossAverage::kDb;
  if (s == "linear") return LossAverage::kLinear;
  return std::nullopt;
}

std::optional<Environment> parse_environment(std::string_view s) {
  for (Environment e : {Environment::kPaper, Environment::kSuburban, Environment::kUrban,
                        Environment::kDenseUrban, Environment::kHighRise}) {
    if (s == to_string(e)) return e;
  }
  return std::nullopt;
}

}  // namespace cosearch::radio
