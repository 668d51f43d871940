#include "skinaid/perception/depth_proximity.hpp"

#include <cmath>
#include <limits>

#include "skinaid/skin/layout_io.hpp"

namespace skinaid::perception {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

DepthProximity::DepthProximity(const model::Model& model, const skin::SkinLayout& layout,
                               const std::string& sensors_dir) {
  layout.validate_against(model).throw_if_any("layout '" + layout.name +
                                              "' does not fit the robot");
  skin::LayoutResponses loaded = skin::load_layout_responses(layout, sensors_dir);
  models_ = std::move(loaded.models);
  int j = 0;
  for (const skin::LinkSkin& l : layout.links) {
    const int li = model.link_index(l.link);
    for (const skin::ProximitySensor& s : l.proximity) {
      const int r = loaded.of_sensor[static_cast<std::size_t>(j)];
      const skin::ResponseModel& rm = models_[static_cast<std::size_t>(r)];
      is_input_.push_back(rm.signal_kind() == skin::SignalKind::kDepthProximity ? 1 : 0);
      if (is_input_.back()) {
        Input in;
        in.index = j;
        in.link = li;
        in.p = s.position;
        in.d = s.direction.normalized();
        in.half_angle = 0.5 * s.fov_deg * kPi / 180.0;
        in.range = rm.max_distance();
        in.response = r;
        inputs_.push_back(in);
      }
      ++j;
    }
  }
  distance_.assign(inputs_.size(), std::numeric_limits<double>::infinity());
}

Status DepthProximity::update(const model::Data& data, const Eigen::Isometry3d& wMb,
                              const DistanceField& field,
                              Eigen::Ref<Eigen::VectorXd> proximity) noexcept {
  if (proximity.size() != static_cast<Eigen::Index>(is_input_.size())) return Status::kSizeMismatch;
  if (!data.valid) return Status::kNotReady;
  const double margin = field.half_voxel_diagonal();
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    const Input& in = inputs_[i];
    const Eigen::Isometry3d wMl = wMb * data.bMl[static_cast<std::size_t>(in.link)];
    const double d =
        field.nearest_in_cone(wMl * in.p, wMl.linear() * in.d, in.half_angle, in.range, margin);
    distance_[i] = d;
    proximity[in.index] = models_[static_cast<std::size_t>(in.response)].signal(d);
  }
  return Status::kOk;
}

}  // namespace skinaid::perception
