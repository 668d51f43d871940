#pragma once
//! \file weight_set.hpp
//! Learned proximity weights, saved per scenario (paper section 7: "a mechanism for switching
//! between sets of learned weights ... a large number of such sets can easily be stored").
//!
//! File format (YAML, versioned):
//! \code{.yaml}
//! format: skinaid-weights
//! version: 1
//! scenario: fridge
//! layout: asibot5-exp2
//! layout_hash: 0123456789abcdef      # skin::layout_hash(); a different layout is refused
//! robot: asibot5
//! date: "2026-12-14T10:00:00Z"
//! produced_by: skinaid replay ...
//! learning: {gamma: 0.08, eta: 0.01, epsilon: 0.2, reference_dt: 0.02, w_max: 1.0}  # w_max
//! optional links:
//!   - link: link2
//!     virtual: [link2_v0, ...]        # row order
//!     proximity: [link2_p0, ...]      # column order
//!     weights: [[k, j, w], ...]       # non-zero entries only
//! \endcode

#include <Eigen/Core>

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/skin/layout.hpp"

namespace skinaid::aid {

constexpr int kWeightFormatVersion = 1;

//! Where one non-zero weight entry was read (filled by load_weight_set()).
struct WeightOrigin {
  int k = 0;      //!< row (virtual sensor)
  int j = 0;      //!< column (proximity sensor)
  SourceLoc loc;  //!< file and line of the `[k, j, w]` entry
};

struct LinkWeights {
  std::string link;
  std::vector<std::string> virtual_ids;    //!< rows
  std::vector<std::string> proximity_ids;  //!< columns
  Eigen::MatrixXd w;                       //!< q x m proximity->virtual weights [1]
  std::vector<WeightOrigin> origins;       //!< file lines of the entries; empty when built in code
};

struct WeightSet {
  int version = kWeightFormatVersion;
  std::string scenario;
  std::string layout;       //!< layout name
  std::string layout_hash;  //!< skin::layout_hash() of the layout the weights belong to
  std::string robot;
  std::string date;  //!< ISO 8601
  std::string produced_by;
  LearningParams learning;  //!< the parameters they were learned with (informative)
  std::vector<LinkWeights> links;
};

//! Zero weights shaped for a layout (one entry per layout link).
WeightSet empty_weight_set(const skin::SkinLayout& layout, const std::string& scenario);

//! Errors when `set` does not belong to `layout` (hash, link names, sensor ids, shapes).
Diagnostics check_compatible(const WeightSet& set, const skin::SkinLayout& layout);

//! Errors for every weight that is non-finite, negative or above `w_max` [1] (the aid's cap,
//! LearningParams::w_max; infinity for none). Each names the entry's file and line when it was
//! loaded from a file (LinkWeights::origins), the link, the [row, column] index and the virtual
//! and proximity sensor ids. Weights above the cap were never learned under it: using them
//! would slow motion more than the configured aid ever could. A relative slack of
//! kWeightCapSlack (params.hpp) absorbs the rounding of learned weights that sit exactly at the
//! cap.
Diagnostics check_weights(const WeightSet& set, double w_max);

//! Write (via path.tmp and rename); throws ConfigError on I/O failure. learning.w_max is
//! written when finite.
void save_weight_set(const WeightSet& set, const std::string& path);
//! Read and check the format; throws ConfigError with file:line messages (wrong format or
//! version, indices out of range, negative or non-finite weights, weights above the file's own
//! learning.w_max when it states one, ...).
WeightSet load_weight_set(const std::string& path);
//! load_weight_set() plus check_weights(set, w_max): pass the aid's LearningParams::w_max.
WeightSet load_weight_set(const std::string& path, double w_max);

//! One weight set per scenario, with the active one selected by name.
class WeightStore {
 public:
  //! Add or replace the set for set.scenario.
  void put(const WeightSet& set);
  bool has(const std::string& scenario) const;
  //! Throws ConfigError listing the known scenarios when absent.
  const WeightSet& get(const std::string& scenario) const;
  std::vector<std::string> scenarios() const;
  //! Save every set as <dir>/<scenario>.weights.yaml (creates dir).
  void save_dir(const std::string& dir) const;
  //! Load every *.weights.yaml in dir; with `w_max` [1], each is checked against that cap.
  static WeightStore load_dir(const std::string& dir,
                              double w_max = std::numeric_limits<double>::infinity());

 private:
  std::map<std::string, WeightSet> sets_;
};

}  // namespace skinaid::aid
