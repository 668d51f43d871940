#pragma once
//! \file response.hpp
//! Infrared proximity sensor response models: distance to a target [m] -> sensor signal, and
//! the inverse, built from datasheet calibration points (paper sections 4.2, 5.2, 6; DESIGN.md
//! "Sensor facts").
//!
//! A ResponseModel interpolates its points with a monotone piecewise cubic Hermite curve
//! (Fritsch-Carlson family: PCHIP tangents, weighted harmonic mean of the neighbouring secant
//! slopes, one-sided shape-preserving end tangents). The curve passes exactly through every
//! point and never overshoots between them, so a strictly monotone set of points gives a
//! strictly monotone response over the valid range and a unique inverse.
//!
//! Outside the valid range the signal saturates as configured:
//!  - closer than valid_range min: `near` (clamp = the signal at min, or a fixed value);
//!  - farther than valid_range max, +inf, or NaN: `far`, the no-object / background value
//!    (clamp = the signal at max, or a fixed value).
//! The saturation values must continue the monotone trend (validated), so the response is
//! monotone (non-strictly) over all distances.
//!
//! signal(), distance() and noise_sd() are loop-safe: no allocation, no exceptions.
//! Construction and loading run at setup and throw ConfigError.
//!
//! Calibration files live in `calib/sensors/<type>.yaml` (one per sensor type, lower case);
//! see load_response_model() for the format.

#include <string>
#include <vector>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"

namespace skinaid::skin {

//! One calibration point.
struct ResponsePoint {
  double distance;  //!< distance from the sensor face to the target [m]
  double signal;    //!< sensor output at that distance [ResponseParams::unit]
};

//! What the signal physically is.
enum class SignalKind {
  kAnalogVoltage,  //!< analog output voltage [V] (Sharp GP2D120)
  kPhotocurrent,   //!< photodiode current, absolute [A] or normalised [1] (Vishay TCND5000)
  kCounts,         //!< digital ADC counts [counts] (Silicon Labs Si1143 16-bit PS measurement)
  //! Proximity [1] derived from a depth camera's distance field (perception/depth_proximity.hpp):
  //! not a physical IR sensor. Sensors of this kind are depth inputs of the link networks; the
  //! skin simulator does not ray-cast them, the depth pipeline fills them.
  kDepthProximity,
};
//! "analog_voltage", "photocurrent", "counts", "depth_proximity".
const char* to_string(SignalKind kind) noexcept;
//! Parse the names above; false (and `out` untouched) for anything else.
bool parse_signal_kind(const std::string& text, SignalKind& out) noexcept;

//! How a saturated signal is chosen outside the valid range.
enum class SaturationMode {
  kClamp,  //!< the curve's value at the nearest end of the valid range
  kValue,  //!< a fixed value (e.g. the background reading with no object)
};

struct SaturationParams {
  SaturationMode near_mode = SaturationMode::kClamp;  //!< closer than valid_range min
  double near_value = 0.0;                            //!< used when near_mode == kValue [unit]
  SaturationMode far_mode = SaturationMode::kClamp;   //!< farther than max, or NaN distance
  double far_value = 0.0;  //!< no-object value, used when far_mode == kValue [unit]
};

//! Measurement noise model: sd(s) = sqrt(sd^2 + (relative * s)^2). The sensor simulation
//! draws the noise; this module only describes it.
struct NoiseParams {
  double sd = 0.0;        //!< signal-independent standard deviation [unit], >= 0
  double relative = 0.0;  //!< standard deviation per unit of signal [1], >= 0
};

//! Per-surface-material modifiers (black, transparent, shiny surfaces are noisy for IR
//! sensors, paper section 6). Parsed and validated now; applied by the sensor simulation in
//! a later step.
struct MaterialParams {
  std::string name;           //!< material name, unique within a model
  double signal_scale = 1.0;  //!< multiplier on the reflected signal [1], > 0
  double noise_scale = 1.0;   //!< multiplier on the noise sd [1], >= 0
};

//! Where the data came from.
struct SourceCitation {
  std::string document;    //!< data sheet / application note name and revision
  std::string figure;      //!< figure or table the points were taken from
  std::string conditions;  //!< target reflectance, LED current, supply, temperature, ...
  std::string url;         //!< where the document was found (informative)
  std::string notes;       //!< how the points were obtained (read off a curve, estimated, ...)
};

//! Locations of the fields in the file they were loaded from (filled by the loader, empty when
//! built in code). validate() reports problems at these when known.
struct ResponseOrigins {
  SourceLoc sensor, signal, points, valid_range, saturation_near, saturation_far, noise, materials,
      units, date;
  std::vector<SourceLoc> point;  //!< one per point, parallel to ResponseParams::points
};

//! Everything a ResponseModel is built from. Plain data; validate() checks it.
struct ResponseParams {
  std::string type;                              //!< sensor type name, e.g. "GP2D120"
  SignalKind kind = SignalKind::kAnalogVoltage;  //!< what the signal is
  std::string unit;                              //!< signal unit, e.g. "V", "1", "counts"
  std::vector<ResponsePoint> points;             //!< distances strictly increasing [m]
  std::vector<std::string> point_notes;          //!< optional provenance per point
  double range_min = 0.0;                        //!< valid range start [m], > 0
  double range_max = 0.0;                        //!< valid range end [m], > range_min
  SaturationParams saturation;                   //!< behaviour outside the valid range
  NoiseParams noise;                             //!< measurement noise description
  std::vector<MaterialParams> materials;         //!< optional, see MaterialParams
  SourceCitation source;                         //!< citation of the points
  std::string description;                       //!< free text
  std::string produced_by;                       //!< who/what wrote the calibration
  std::string date;                              //!< YYYY-MM-DD, empty if unknown
  ResponseOrigins origins;                       //!< file locations for messages

  //! Every problem, each as "<field>: what was expected, got what", located at the field's
  //! origin when known and at `where` otherwise: fewer than 2 points, non-finite values,
  //! negative distances, non-increasing distances, invalid or inverted valid range, range
  //! outside the points, signal not strictly monotone over the valid range, saturation values
  //! that break the monotone trend, negative noise terms, bad materials, empty type/unit,
  //! malformed date.
  Diagnostics validate(const SourceLoc& where) const;
};

class ResponseModel {
 public:
  //! Validates and builds the interpolant. Throws ConfigError listing every problem.
  explicit ResponseModel(ResponseParams params);

  //! Signal at a distance [m] -> [unit]. Inside the valid range: the monotone curve through
  //! the points (exact at the points). Closer than min (including negative distances and
  //! -inf): the near saturation value. Farther than max, +inf or NaN: the far (no-object)
  //! value. Never throws, never allocates.
  double signal(double distance_m) const noexcept;

  //! Inverse over the valid range: the distance [m] whose signal is `signal` (bisection to
  //! about 1e-12 m). kOk and `distance_m` set on success. kNonFinite for NaN/inf and
  //! kOutOfRange when the signal lies outside [min, max] of the signals the valid range
  //! produces (e.g. the no-object background); `distance_m` is left unchanged then.
  Status distance(double signal, double& distance_m) const noexcept;

  //! Noise standard deviation at a signal level [unit] (see NoiseParams). NaN in, NaN out.
  double noise_sd(double signal) const noexcept;

  const std::string& type() const noexcept { return params_.type; }
  SignalKind signal_kind() const noexcept { return params_.kind; }
  const std::string& unit() const noexcept { return params_.unit; }
  //! Valid range [m].
  double min_distance() const noexcept { return params_.range_min; }
  double max_distance() const noexcept { return params_.range_max; }
  const std::vector<ResponsePoint>& points() const noexcept { return params_.points; }
  const NoiseParams& noise() const noexcept { return params_.noise; }
  const SaturationParams& saturation() const noexcept { return params_.saturation; }
  const std::vector<MaterialParams>& materials() const noexcept { return params_.materials; }
  const SourceCitation& source() const noexcept { return params_.source; }
  const ResponseParams& params() const noexcept { return params_; }

  //! Signal at the ends of the valid range [unit].
  double signal_at_min() const noexcept { return s_at_min_; }
  double signal_at_max() const noexcept { return s_at_max_; }
  //! Saturation values actually returned outside the range [unit].
  double near_signal() const noexcept { return near_; }
  double far_signal() const noexcept { return far_; }
  //! True when the signal grows as the target comes closer (all shipped IR sensors).
  bool increases_when_closer() const noexcept { return s_at_min_ > s_at_max_; }

 private:
  double curve(double distance_m) const noexcept;  // inside [points.front, points.back]

  ResponseParams params_;
  std::vector<double> tangents_;  // d signal / d distance at each point [unit/m]
  double s_at_min_ = 0.0;
  double s_at_max_ = 0.0;
  double near_ = 0.0;
  double far_ = 0.0;
};

//! Load a calibration file. Format (all distances in metres):
//! \code
//! sensor: GP2D120                      # type name
//! description: free text               # optional
//! signal: {kind: analog_voltage, unit: V}   # kind: analog_voltage | photocurrent | counts
//!                                      #   | depth_proximity
//! source: {document: ..., figure: ..., conditions: ..., url: ..., notes: ...}
//!                                      # document required, the rest optional
//! points:                              # [distance_m, signal] or [distance_m, signal, note]
//!   - [0.04, 2.65, "table: typ"]
//! valid_range: [0.04, 0.40]            # [min_m, max_m]
//! saturation: {near: clamp, far: 0.30} # each: clamp or a number [unit]
//! noise: {sd: 0.02, relative: 0.02}    # relative optional (default 0)
//! materials:                           # optional
//!   black: {signal_scale: 0.3, noise_scale: 3}
//! units: {distance: m, signal: V}      # must match signal.unit
//! produced_by: what wrote the file
//! date: 2026-12-14
//! \endcode
//! Unknown keys are errors. Throws ConfigError whose message lists every problem as
//! `file:line: <context>: what was expected, got what` (missing file and malformed YAML
//! included).
ResponseModel load_response_model(const std::string& path);

//! Load `<sensors_dir>/<lower-case type>.yaml` for a type name (case-insensitive, e.g.
//! "GP2D120" or "si1143") and check that the file's `sensor` matches. Throws ConfigError when
//! the type name is not a plain identifier or the file is absent (the message lists the
//! known *.yaml files in the directory).
ResponseModel response_model_for_type(const std::string& type, const std::string& sensors_dir);

}  // namespace skinaid::skin
