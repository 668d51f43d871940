#pragma once
// A one-sensor skin for speed and separation tests: one link, one proximity sensor at the
// origin looking +x, one taxel at the origin with outward normal +y, and a linear response
// model (signal 1 at 0.01 m falling to 0.1 at 2 m; 1 closer, 0 beyond: nothing in range).

#include <string>

#include "skinaid/skin/layout.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::testing {

inline skin::SkinLayout one_sensor_layout() {
  skin::SkinLayout L;
  L.name = "one-sensor";
  skin::LinkSkin l;
  l.link = "l";
  skin::ProximitySensor p;
  p.id = "p0";
  p.type = "linear";
  p.position = {0, 0, 0};
  p.direction = {1, 0, 0};
  l.proximity = {p};
  skin::Taxel t;
  t.id = "t0";
  t.position = {0, 0, 0};
  t.normal = {0, 1, 0};
  t.area = 1e-4;
  l.taxels = {t};
  skin::VirtualSensor v;
  v.id = "v0";
  v.direction = {1, 0, 0};
  l.virtual_sensors = {v};
  L.links = {l};
  return L;
}

inline skin::ResponseParams linear_response_params() {
  skin::ResponseParams r;
  r.type = "linear";
  r.kind = skin::SignalKind::kDepthProximity;
  r.unit = "1";
  r.points = {{0.01, 1.0}, {2.0, 0.1}};
  r.range_min = 0.01;
  r.range_max = 2.0;
  r.saturation.near_mode = skin::SaturationMode::kValue;
  r.saturation.near_value = 1.0;
  r.saturation.far_mode = skin::SaturationMode::kValue;
  r.saturation.far_value = 0.0;
  r.source.document = "test fixture";
  return r;
}

inline skin::LayoutResponses one_sensor_responses() {
  skin::LayoutResponses r;
  r.models.emplace_back(linear_response_params());
  r.of_sensor = {0};
  return r;
}

}  // namespace skinaid::testing
