// The operating map for the page: afsd-model map's drawing (tools/plot/feeder_figures.hpp) as SVG,
// for the model the daemon runs now (geometry, powder and drive limits from its configuration
// sample, RF_crit and the calibrated coefficients from its prediction, the gap in use) with the DEM
// results at that gap as points, and where the drawing puts values, so the page can place the live
// point on it. Drawn again only when one of those changes.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <mutex>
#include <string>

#include "config/feeder_config.hpp"

namespace afsd::web {

struct MapPicture {
  std::string svg;
  nlohmann::json placement;  // afsd-model map --json's keys: plot_area_px, x, y, width_px, ...
};

class LiveMap {
 public:
  static constexpr int kWidthPx = 900;
  static constexpr int kHeightPx = 600;

  // `config`: where the powder files are found (the knee smoothing is not on DDS).
  explicit LiveMap(config::FeederConfig config) : config_(std::move(config)) {}

  // Null until the daemon's configuration and prediction have arrived (`state` is /api/state's
  // object, `dem` /api/dem's list). Throws std::runtime_error when the picture cannot be drawn.
  std::shared_ptr<const MapPicture> picture(const nlohmann::json& state, const nlohmann::json& dem);

 private:
  config::FeederConfig config_;
  std::mutex mutex_;
  std::string key_;  // what the cached picture was drawn from
  std::shared_ptr<const MapPicture> picture_;
};

}  // namespace afsd::web
