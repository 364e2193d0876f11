#pragma once

#include <cmath>

/// Named unit conversions (MODEL §4, "Units"). Powers are dBm at interfaces and watts inside,
/// losses are dB, gains are linear. Nothing converts implicitly: every change of unit is one of
/// these calls.
namespace cosearch::radio {

/// Power in dBm to watts: P_W = 10^((P_dBm - 30) / 10).
inline double dbm_to_w(double power_dbm) { return std::pow(10.0, (power_dbm - 30.0) / 10.0); }
/// Power in watts (> 0) to dBm: 10 lg(P_W) + 30.
inline double w_to_dbm(double power_w) { return 10.0 * std::log10(power_w) + 30.0; }
/// A ratio in dB to a linear factor: 10^(x_dB / 10).
inline double db_to_linear(double ratio_db) { return std::pow(10.0, ratio_db / 10.0); }
/// A linear ratio (> 0) to dB: 10 lg(x).
inline double linear_to_db(double ratio) { return 10.0 * std::log10(ratio); }
/// A loss in dB to the linear gain it leaves: 10^(-L_dB / 10).
inline double loss_db_to_gain(double loss_db) { return std::pow(10.0, -loss_db / 10.0); }

}  // namespace cosearch::radio
