// Where a figure puts values, as JSON: what afsd-model's --json reports of every figure and what
// afsd-web's /api/map gives the page to place the live point (tools/plot/feeder_figures.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include "tools/plot/feeder_figures.hpp"

namespace afsd::plot {

// {"plot_area_px": {left, top, right, bottom}, "x": {quantity, min, max, scale}, "y": {...}}
inline nlohmann::json placement_json(const Placement& p) {
  auto axis = [](const AxisPlacement& a) {
    return nlohmann::json{{"quantity", a.quantity}, {"min", a.min}, {"max", a.max}, {"scale", "linear"}};
  };
  return {{"plot_area_px",
           {{"left", p.plot_area_px.x0},
            {"top", p.plot_area_px.y0},
            {"right", p.plot_area_px.x1},
            {"bottom", p.plot_area_px.y1}}},
          {"x", axis(p.x)},
          {"y", axis(p.y)}};
}

}  // namespace afsd::plot
