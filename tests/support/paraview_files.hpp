// ParaView files read back as ParaView reads them (tinyxml2): a .pvd time series index and the
// .vtu files it lists (io::PvdSeries, models/dem/io/vtk.hpp).
#pragma once

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "models/dem/vec3.hpp"

namespace afsd::test {

// One dataset of a .pvd index as ParaView reads it.
struct PvdEntry {
  double timestep;
  int part;
  std::string name, file;
};

inline std::vector<PvdEntry> read_pvd(const std::filesystem::path& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  const auto* root = doc.FirstChildElement("VTKFile");
  EXPECT_NE(root, nullptr);
  EXPECT_STREQ(root->Attribute("type"), "Collection");
  std::vector<PvdEntry> out;
  for (const auto* d = root->FirstChildElement("Collection")->FirstChildElement("DataSet"); d != nullptr;
       d = d->NextSiblingElement("DataSet")) {
    out.push_back(
        {d->DoubleAttribute("timestep"), d->IntAttribute("part"), d->Attribute("name"), d->Attribute("file")});
  }
  return out;
}

// A .vtu file's points and the names of its point arrays.
struct Vtu {
  std::vector<dem::Vec3> points;
  std::size_t cells = 0;
  std::vector<std::string> point_arrays;
};

inline Vtu read_vtu(const std::filesystem::path& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  const auto* piece =
      doc.FirstChildElement("VTKFile")->FirstChildElement("UnstructuredGrid")->FirstChildElement("Piece");
  Vtu v;
  v.cells = piece->Unsigned64Attribute("NumberOfCells");
  std::istringstream xyz(piece->FirstChildElement("Points")->FirstChildElement("DataArray")->GetText());
  for (dem::Vec3 p; xyz >> p.x >> p.y >> p.z;) v.points.push_back(p);
  EXPECT_EQ(v.points.size(), piece->Unsigned64Attribute("NumberOfPoints")) << path;
  if (const auto* data = piece->FirstChildElement("PointData")) {
    for (const auto* a = data->FirstChildElement("DataArray"); a != nullptr; a = a->NextSiblingElement("DataArray")) {
      v.point_arrays.emplace_back(a->Attribute("Name"));
    }
  }
  return v;
}

}  // namespace afsd::test
