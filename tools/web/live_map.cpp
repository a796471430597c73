#include "tools/web/live_map.hpp"

#include <cmath>

#include "tools/plot/canvas.hpp"
#include "tools/plot/feeder_figures.hpp"
#include "tools/plot/placement_json.hpp"

namespace afsd::web {

std::shared_ptr<const MapPicture> LiveMap::picture(const nlohmann::json& state, const nlohmann::json& dem) {
  const nlohmann::json& c = state["configuration"];
  const nlohmann::json& p = state["prediction"];
  if (!c.is_object() || !p.is_object()) return nullptr;
  auto num = [](const nlohmann::json& j, const char* key) { return j.value(key, 0.0); };

  const std::string powder = p.value("powder_name", std::string());
  const double gap_mm = num(p, "gap_mm");
  std::vector<plot::ObservedPoint> points;
  for (const auto& d : dem) {
    if (d.value("powder_name", std::string()) == powder &&
        std::abs(num(d, "gap_mm") - gap_mm) <= plot::kSameGapToleranceMm) {
      points.push_back({num(d, "u_mm_s"), num(d, "omega_rpm"), num(d, "mfr_g_s"), d.value("jammed", false)});
    }
  }
  const nlohmann::json key_json{c["funnel_inner_diameter_mm"],
                                c["blade_diameter_mm"],
                                c["shaft_diameter_mm"],
                                c["pitch_mm"],
                                c["blade_thickness_mm"],
                                c["powder_density_kg_m3"],
                                c["powder_d50_mm"],
                                c["jam_margin_fraction"],
                                c["omega_max_rpm"],
                                c["u_max_mm_s"],
                                powder,
                                gap_mm,
                                p["rf_crit"],
                                p["phi_gap"],
                                p["phi_screw_eta"],
                                points.size()};
  const std::string key = key_json.dump();

  std::lock_guard<std::mutex> lock(mutex_);
  if (picture_ && key == key_) return picture_;

  feeder::ScrewGeometry geometry{num(c, "funnel_inner_diameter_mm"), num(c, "blade_diameter_mm"),
                                 num(c, "shaft_diameter_mm"), num(c, "pitch_mm"), num(c, "blade_thickness_mm")};
  feeder::PowderPhysics physics{num(c, "powder_density_kg_m3"), num(c, "powder_d50_mm"), num(p, "rf_crit")};
  feeder::MfrCoefficients mfr;
  try {
    mfr = config::with_powder(config_, powder).powder.mfr;  // the knee smoothing of the powder file
  } catch (const std::exception&) {
    // A powder the daemon found and this host does not: the default smoothing, the rest from DDS.
  }
  mfr.phi_gap = num(p, "phi_gap");
  mfr.phi_screw_eta = num(p, "phi_screw_eta");
  const plot::OperatingMap map(
      {.model = feeder::FeederModel(geometry, physics, mfr),
       .powder_name = powder,
       .gap_mm = gap_mm,
       .limits = {num(c, "jam_margin_fraction"), num(c, "omega_max_rpm"), num(c, "u_max_mm_s")},
       .points = std::move(points),
       .width_px = kWidthPx,
       .height_px = kHeightPx});
  auto picture = std::make_shared<MapPicture>();
  picture->svg = plot::svg_text(kWidthPx, kHeightPx, [&](cairo_t* cr) { map.draw(cr); });
  picture->placement = plot::placement_json(map.placement());
  picture->placement["width_px"] = kWidthPx;
  picture->placement["height_px"] = kHeightPx;
  picture->placement["powder"] = powder;
  picture->placement["gap_mm"] = gap_mm;
  picture->placement["rf_crit"] = p["rf_crit"];
  picture->placement["phi_gap"] = p["phi_gap"];
  picture->placement["phi_screw_eta"] = p["phi_screw_eta"];
  picture->placement["mfr_contours_g_s"] = map.mfr_levels_g_s();
  picture->placement["points"] = key_json.back();  // the DEM points drawn
  key_ = key;
  picture_ = std::move(picture);
  return picture_;
}

}  // namespace afsd::web
