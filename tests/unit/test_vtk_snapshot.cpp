// The ParaView snapshot: well-formed VTK XML with one value per cell in every cell array.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "engine/experiment/vtk_snapshot.h"
#include "temp_dir.h"

namespace edwards {
namespace {

using test_support::TempDir;

// A floor, a decagon resting slightly into it and a pentagon pressed onto the decagon, after a
// few steps: two grains, one wall, two touching contacts (grain-grain and grain-wall).
World touching_world() {
  WorldConfig c;
  c.time_step = 1e-5;
  World w(c);
  w.add_wall({-1.0, -0.05}, {1.0, 0.0});
  const int decagon = w.add_regular_shape(10, 0.01);
  const int pentagon = w.add_regular_shape(5, 0.008);
  const double bottom = 0.01 * std::sin(2.0 * std::acos(-1.0) / 5.0);
  w.add_body(decagon, {0.0, bottom - 1e-5}, 0.0, {0.01, 0.0}, 0.5);
  w.add_body(pentagon, {0.0, 2.0 * bottom + 0.008 - 2e-4}, -std::acos(-1.0) / 2.0, {}, 0.0);
  for (int k = 0; k < 5; ++k) w.step({0.0, -9.81});
  return w;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long long attribute(const std::string& xml, const std::string& name) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(xml, m, std::regex(" " + name + "=\"([0-9]+)\""))) << name;
  return m.empty() ? -1 : std::stoll(m[1]);
}

struct Array {
  int components = 1;
  std::vector<double> values;
};

// Named DataArrays in document order; Lines and Polys both have `connectivity` and `offsets`,
// so those get the enclosing element as a prefix.
std::map<std::string, Array> arrays(const std::string& xml) {
  std::map<std::string, Array> out;
  const std::regex re(
      "<(Lines|Polys|Points|CellData|FieldData)[ >]|<DataArray ([^>]*)>([^<]*)</DataArray>");
  std::string section;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), re); it != std::sregex_iterator();
       ++it) {
    const std::smatch& m = *it;
    if (m[1].matched) {
      section = m[1];
      continue;
    }
    const std::string attrs = m[2];
    std::smatch name;
    std::regex_search(attrs, name, std::regex("Name=\"([^\"]+)\""));
    Array a;
    std::smatch comps;
    if (std::regex_search(attrs, comps, std::regex("NumberOfComponents=\"([0-9]+)\""))) {
      a.components = std::stoi(comps[1]);
    }
    std::istringstream values(m[3]);
    for (std::string token; values >> token;) a.values.push_back(std::stod(token));
    out[section + "/" + std::string(name[1])] = a;
  }
  return out;
}

TEST(VtkSnapshot, CountsOfPointsCellsAndCellValuesAgree) {
  const World w = touching_world();
  ASSERT_EQ(w.touching_contact_count(), 2) << "the scene must have both kinds of contact";
  TempDir dir;
  const std::string path = dir.file("snapshot.vtp");
  write_vtk_snapshot(w, path);
  const std::string xml = read(path);

  const long long lines = attribute(xml, "NumberOfLines");
  const long long polys = attribute(xml, "NumberOfPolys");
  const long long points = attribute(xml, "NumberOfPoints");
  EXPECT_EQ(lines, 2);
  EXPECT_EQ(polys, 3);  // two grains and the wall
  // Grain and wall vertices, then 3 points for the grain-grain and 2 for the wall contact.
  EXPECT_EQ(points, 10 + 5 + 4 + 3 + 2);

  const auto a = arrays(xml);
  EXPECT_EQ(a.at("Points/Points").values.size(), static_cast<std::size_t>(3 * points));
  for (const char* cells : {"Lines", "Polys"}) {
    const Array& offsets = a.at(std::string(cells) + "/offsets");
    const Array& connectivity = a.at(std::string(cells) + "/connectivity");
    EXPECT_EQ(offsets.values.size(), static_cast<std::size_t>(cells[0] == 'L' ? lines : polys));
    EXPECT_EQ(offsets.values.back(), static_cast<double>(connectivity.values.size()));
    for (double p : connectivity.values) {
      EXPECT_GE(p, 0.0);
      EXPECT_LT(p, static_cast<double>(points));
    }
  }
  EXPECT_EQ(a.at("Polys/offsets").values, (std::vector<double>{10, 15, 19}));
  const std::size_t cells = static_cast<std::size_t>(lines + polys);
  std::size_t cell_arrays = 0;
  for (const auto& [name, array] : a) {
    if (name.rfind("CellData/", 0) != 0) continue;
    ++cell_arrays;
    EXPECT_EQ(array.values.size(), cells * static_cast<std::size_t>(array.components)) << name;
  }
  EXPECT_EQ(cell_arrays, 10u);

  // Lines come first in cell order: contacts, then grains 0 and 1, then the wall.
  EXPECT_EQ(a.at("CellData/id").values, (std::vector<double>{-1, -1, 0, 1, 0}));
  EXPECT_EQ(a.at("CellData/is_wall").values, (std::vector<double>{0, 0, 0, 0, 1}));
  EXPECT_EQ(a.at("CellData/sides").values, (std::vector<double>{0, 0, 10, 5, 4}));
  EXPECT_EQ(a.at("CellData/velocity").values[3 * 2], w.velocity(0).x) << "round-trip numbers";
  EXPECT_EQ(a.at("CellData/angular_velocity").values[2], w.angular_velocity(0));
  // The force on i of each contact.
  std::size_t k = 0;
  for (std::size_t r = 0; r < w.contacts().size(); ++r) {
    if (!w.contacts()[r].touching) continue;
    const ContactOutput& o = w.contact_outputs()[r];
    const Vec2 f = -o.force.normal * o.normal - o.force.tangential * perp(o.normal);
    EXPECT_GT(o.force.normal, 0.0);
    EXPECT_EQ(a.at("CellData/normal_force").values[k], o.force.normal);
    EXPECT_EQ(a.at("CellData/force").values[3 * k], f.x);
    EXPECT_EQ(a.at("CellData/force").values[3 * k + 1], f.y);
    ++k;
  }
  EXPECT_EQ(a.at("FieldData/TimeValue").values, (std::vector<double>{w.time()}));
}

TEST(VtkSnapshot, IsWellFormedXmlAndVtkReadsIt) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  TempDir dir;
  const std::string path = dir.file("snapshot.vtp");
  const std::string script = dir.file("check.py");
  write_vtk_snapshot(touching_world(), path);
  // Well-formed XML always; where VTK's Python bindings are installed (python3-vtk9), also
  // what VTK's own reader makes of it: 2 lines, 3 polygons, every cell array one per cell.
  std::ofstream(script) << R"py(import sys
import xml.etree.ElementTree as E
root = E.parse(sys.argv[1]).getroot()
assert root.get("type") == "PolyData" and root.find("PolyData/Piece") is not None
try:
    import vtk
except ImportError:
    sys.exit(0)
r = vtk.vtkXMLPolyDataReader()
r.SetFileName(sys.argv[1])
r.Update()
assert r.GetErrorCode() == 0
d = r.GetOutput()
assert (d.GetNumberOfLines(), d.GetNumberOfPolys(), d.GetNumberOfPoints()) == (2, 3, 24)
c = d.GetCellData()
assert c.GetNumberOfArrays() == 10
for k in range(c.GetNumberOfArrays()):
    assert c.GetArray(k).GetNumberOfTuples() == 5, c.GetArray(k).GetName()
assert [c.GetArray("id").GetValue(k) for k in range(5)] == [-1, -1, 0, 1, 0]
assert d.GetCell(0).GetNumberOfPoints() == 3 or d.GetCell(1).GetNumberOfPoints() == 3
)py";
  const std::string command = "/usr/bin/python3 '" + script + "' '" + path + "'";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

TEST(VtkSnapshot, AnUnwritablePathIsNamedInTheError) {
  TempDir dir;
  const std::string path = dir.file("missing/snapshot.vtp");
  try {
    write_vtk_snapshot(touching_world(), path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edwards
